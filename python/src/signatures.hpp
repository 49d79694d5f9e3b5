// Real signatures for the extension's functions: pybind11 (2.10) writes a C++-flavoured
// signature (`spec: handle`) into each function's docstring, which inspect.signature cannot
// read, so that inspect, help() and type checkers' stub tests see `(*args, **kwargs)` at best.
#pragma once

#include <pybind11/pybind11.h>

namespace rewardc::python {

// Rewrites the docstring of every pybind11 function of `m` (module functions, and the methods,
// static methods and constructors of its classes, overloads included) into CPython's
// text-signature form, `name(self, /, a, b=1, *, c=None)\n--\n\n<docstring>`, from the
// function records: argument names, defaults whose repr is a Python literal (else `...`),
// positional-only and keyword-only markers, *args and **kwargs. An overloaded function reads
// `(*args, **kwargs)` and lists each overload's signature and docstring. Each class gets a
// `__signature__`, its __init__'s without self, so that inspect.signature(cls) works.
// Called once, after every binding is defined: a later overload would rebuild the docstring.
// It first adds the private submodule _signature_cases, a function of each shape it handles,
// which tests/python/test_signatures.py checks.
void install_signatures(pybind11::module_& m);

}  // namespace rewardc::python
