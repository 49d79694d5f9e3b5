// The extension module rewardc._rewardc; the package rewardc (python/rewardc) re-exports it
// with the pure-Python parts (errors, train, the Gymnasium adapter).
#include "python_module.hpp"
#include "signatures.hpp"

PYBIND11_MODULE(_rewardc, m) {
  m.doc() = "rewardc's compiler and dynamic agents (docs/python.md)";
  rewardc::python::bind_compiler(m);
  rewardc::python::bind_environment(m);
  rewardc::python::bind_agent(m);
  rewardc::python::install_signatures(m);  // last: it reads every binding above
}
