// How the text signatures are made: see signatures.hpp. This reads pybind11 2.10's internal
// function_record (pybind11/attr.h) and the PyMethodDef it shares with the function object;
// tests/python/test_signatures.py checks the result on every public callable, so a pybind11
// whose records changed shows up there.
#include "signatures.hpp"

#include <pybind11/stl.h>

#include <cstdlib>
#include <cstring>
#include <limits>
#include <string>
#include <unordered_set>
#include <vector>

namespace rewardc::python {

// A namespace of its own rather than an anonymous one: the unity build compiles this file in
// one unit with the other bindings, whose anonymous namespaces would share its names.
namespace text_signatures {

namespace py = pybind11;
using py::detail::function_record;

// The record behind a pybind11 function (or an instance method or static method wrapping
// one); nullptr for anything else, such as the slot wrappers every class inherits.
function_record* record_of(py::handle f) {
  if (PyObject_TypeCheck(f.ptr(), &PyStaticMethod_Type)) {
    f = py::getattr(f, "__func__", py::none());
  }
  f = py::detail::get_function(f);  // unwraps instancemethod and bound method
  if (!f || !PyCFunction_Check(f.ptr())) {
    return nullptr;
  }
  PyObject* self = PyCFunction_GET_SELF(f.ptr());
  if (self == nullptr || !PyCapsule_CheckExact(self)) {
    return nullptr;
  }
  const auto capsule = py::reinterpret_borrow<py::capsule>(self);
  if (!py::detail::is_function_record_capsule(capsule)) {
    return nullptr;
  }
  return capsule.get_pointer<function_record>();
}

// A default as the signature shows it: its repr when that reads back as an equal literal
// (None, numbers, strings, lists of them), since inspect evaluates each default of a text
// signature with ast.literal_eval and gives up on the whole signature otherwise.
std::string default_text(py::handle value) {
  try {
    const std::string text = py::repr(value);
    const py::object back = py::module_::import("ast").attr("literal_eval")(text);
    if (back.get_type().is(value.get_type()) && back.equal(value)) {
      return text;
    }
  } catch (const py::error_already_set&) {
  }
  return "...";
}

// The parameter list of one overload, parenthesized. `with_self`: a method's own `self`
// (positional only, as CPython's builtins write it), else left out as a caller sees it.
std::string parameter_list(const function_record& r, bool with_self) {
  const std::size_t count = r.nargs - r.has_args - r.has_kwargs;  // the named parameters
  const std::size_t keyword_from = r.nargs_pos;                   // *args or `*` go here
  // Positional only: up to nargs_pos_only, a method's self, and any argument without a
  // py::arg name, which the dispatcher cannot match to a keyword.
  std::size_t positional_only = r.nargs_pos_only;
  if (r.is_method) {
    positional_only = std::max<std::size_t>(positional_only, 1);
  }
  for (std::size_t i = 0; i < std::min(count, keyword_from); ++i) {
    if (i >= r.args.size() || r.args[i].name == nullptr || r.args[i].name[0] == '\0') {
      positional_only = std::max(positional_only, i + 1);
    }
  }
  const std::size_t first = r.is_method && !with_self ? 1 : 0;
  std::vector<std::string> parts;
  for (std::size_t i = first; i <= count; ++i) {
    if (i == keyword_from) {
      if (r.has_args) {
        parts.emplace_back("*args");
      } else if (i < count) {
        parts.emplace_back("*");
      }
    }
    if (i == count) {
      break;
    }
    std::string part;
    if (i < r.args.size() && r.args[i].name != nullptr && r.args[i].name[0] != '\0') {
      part = r.args[i].name;
    } else if (i == 0 && r.is_method) {
      part = "self";
    } else {
      part = "arg" + std::to_string(i - (r.is_method ? 1 : 0));
    }
    if (i < r.args.size() && r.args[i].value) {
      part += "=" + default_text(r.args[i].value);
    }
    parts.push_back(std::move(part));
    if (i + 1 == positional_only && i >= first) {
      parts.emplace_back("/");
    }
  }
  if (r.has_kwargs) {
    parts.emplace_back("**kwargs");
  }
  std::string out = "(";
  for (std::size_t k = 0; k < parts.size(); ++k) {
    out += (k == 0 ? "" : ", ") + parts[k];
  }
  return out + ")";
}

std::string user_doc(const function_record& r) {
  return r.doc != nullptr ? r.doc : "";
}

// The whole docstring: the text signature, then the user's text (one overload), or each
// overload's signature as a caller writes it, numbered, with its own text.
std::string docstring(const char* name, const function_record& head, py::handle scope) {
  std::string doc = name;
  if (head.next == nullptr) {
    doc += parameter_list(head, true) + "\n--\n\n" + user_doc(head);
    return doc;
  }
  doc += head.is_method ? "(self, /, *args, **kwargs)" : "(*args, **kwargs)";
  doc += "\n--\n\nOverloaded function.\n";
  // A constructor's overloads read as calls of the class, which is how they are called.
  std::string shown = name;
  if (head.is_constructor && std::strcmp(name, "__init__") == 0 && PyType_Check(scope.ptr())) {
    shown = py::str(scope.attr("__name__"));
  }
  int index = 0;
  for (const function_record* it = &head; it != nullptr; it = it->next) {
    doc += "\n" + std::to_string(++index) + ". " + shown + parameter_list(*it, false) + "\n";
    const std::string text = user_doc(*it);
    if (!text.empty()) {
      doc += "\n" + text + "\n";
    }
  }
  return doc;
}

class Installer {
 public:
  void module(py::module_ m) {
    const std::string name = py::str(m.attr("__name__"));
    for (auto [key, value] : py::reinterpret_borrow<py::dict>(m.attr("__dict__"))) {
      if (PyModule_Check(value.ptr())) {
        const std::string inner = py::str(value.attr("__name__"));
        if (inner.rfind(name + ".", 0) == 0 && seen_.insert(value.ptr()).second) {
          module(py::reinterpret_borrow<py::module_>(value));
        }
      } else if (PyType_Check(value.ptr())) {
        if (std::string(py::str(py::getattr(value, "__module__", py::str("")))) == name) {
          type(value);
        }
      } else {
        function(value);
      }
    }
  }

 private:
  void type(py::handle cls) {
    if (!seen_.insert(cls.ptr()).second) {
      return;
    }
    // A copy: a class's __dict__ is a mappingproxy, and __signature__ is added to it below.
    const py::dict members(cls.attr("__dict__"));
    for (auto [key, value] : members) {
      if (PyType_Check(value.ptr())) {
        type(value);  // a nested class
      } else {
        function(value);
      }
    }
    if (members.contains("__init__") && record_of(members["__init__"]) != nullptr) {
      // __init__'s signature without self: what inspect.signature(cls) would say if it looked
      // at a builtin __init__ (it does not).
      const py::object signature =
          py::module_::import("inspect").attr("signature")(members["__init__"]);
      py::list parameters(signature.attr("parameters").attr("values")());
      if (py::len(parameters) > 0 && std::string(py::str(parameters[0].attr("name"))) == "self") {
        parameters.attr("pop")(0);
      }
      py::setattr(cls, "__signature__",
                  signature.attr("replace")(py::arg("parameters") = parameters));
    }
  }

  void function(py::handle f) {
    function_record* head = record_of(f);
    if (head == nullptr) {
      return;
    }
    if (PyObject_TypeCheck(f.ptr(), &PyStaticMethod_Type)) {
      f = f.attr("__func__");
    }
    f = py::detail::get_function(f);
    if (!seen_.insert(f.ptr()).second) {
      return;
    }
    // The function object's PyMethodDef is the one pybind11 made for the chain; its doc was
    // strdup'ed and is freed with std::free when the chain is destroyed, so its replacement
    // is malloc'ed too.
    PyMethodDef* def = reinterpret_cast<PyCFunctionObject*>(f.ptr())->m_ml;
    const std::string doc = docstring(def->ml_name, *head, head->scope);
    char* copy = static_cast<char*>(std::malloc(doc.size() + 1));
    if (copy == nullptr) {
      throw std::bad_alloc();
    }
    std::memcpy(copy, doc.c_str(), doc.size() + 1);
    std::free(const_cast<char*>(def->ml_doc));
    def->ml_doc = copy;
  }

  std::unordered_set<PyObject*> seen_;
};

// One function of each shape the rewriting meets, for tests/python/test_signatures.py: the
// bindings of the day have few of them (no positional-only marker, *args, non-literal default,
// static method or overloaded constructor), the ones added later may have any.
void bind_cases(py::module_& m) {
  py::module_ cases = m.def_submodule("_signature_cases", "Signature shapes, for the tests.");
  cases.def(
      "positional", [](int a, int b, int c, int d) { return a + b + c + d; }, py::arg("a"),
      py::arg("b"), py::pos_only(), py::arg("c"), py::arg("d") = 2, "Positional-only a and b.");
  cases.def(
      "star",
      [](int a, const py::args& rest, int b, const py::kwargs&) {
        return a + b + static_cast<int>(rest.size());
      },
      py::arg("a"), py::arg("b") = 1, "A, *args, keyword-only b, **kwargs.");
  cases.def(
      "unnamed", [](int a, int b) { return a - b; }, "No py::arg: positional only.");
  cases.def(
      "defaults", [](py::object, py::object, py::object, py::object) { return 0; },
      py::arg("inf") = py::float_(std::numeric_limits<double>::infinity()),
      py::arg("text") = "it's\n", py::arg("nested") = std::vector<std::vector<int>>{{1}, {}},
      py::arg("obj") = py::module_::import("builtins").attr("object")(),
      "Defaults that are literals and defaults that are not.");
  struct Shape {
    int n = 0;
  };
  py::class_<Shape>(cases, "Shape", "A class with every kind of method.")
      .def(py::init<>(), "An empty shape.")
      .def(py::init([](int n) { return Shape{n}; }), py::arg("n"), "A shape of n.")
      .def_static(
          "make", [](int n) { return Shape{n}; }, py::arg("n"), "A static method.")
      .def(
          "scaled", [](const Shape& s, int k) { return s.n * k; }, py::arg("k") = 1, "A method.")
      .def(
          "pick", [](const Shape& s, int k) { return s.n + k; }, py::arg("k"), "By an int.")
      .def(
          "pick", [](const Shape& s, const std::string& k) { return std::to_string(s.n) + k; },
          py::arg("name"), "By a name.");
}

}  // namespace text_signatures

void install_signatures(pybind11::module_& m) {
  text_signatures::bind_cases(m);
  text_signatures::Installer().module(m);
}

}  // namespace rewardc::python
