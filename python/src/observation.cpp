// Observations between Python and the runtime: checked once at the boundary, so that nothing
// out of a slot's domain ever reaches an agent's index arithmetic.
#include <cstring>
#include <limits>
#include <string>

#include <fmt/format.h>
#include <pybind11/numpy.h>

#include "python_module.hpp"

namespace rewardc::python {

namespace {

[[noreturn]] void out_of_domain(const ObservationLayout& layout, std::size_t s, long long value,
                                const char* what) {
  const SensorLayout& slot = layout[s];
  throw py::value_error(fmt::format("{}[{}] ({}): {} is outside the slot's domain {} .. {}", what,
                                    s, slot.name, value, slot.lowest,
                                    std::int64_t{slot.lowest} + slot.values - 1));
}

void check_value(const ObservationLayout& layout, std::size_t s, long long value,
                 const char* what) {
  const SensorLayout& slot = layout[s];
  if (value < slot.lowest || value > std::int64_t{slot.lowest} + slot.values - 1) [[unlikely]] {
    out_of_domain(layout, s, value, what);
  }
}

std::string type_name(py::handle h) {
  return py::str(py::type::of(h).attr("__name__"));
}

[[noreturn]] void wrong_length(const ObservationLayout& layout, std::size_t got, const char* what) {
  std::string names;
  for (std::size_t s = 0; s < layout.size() && s < 6; ++s) {
    names += (s == 0 ? "" : ", ") + layout[s].name;
  }
  if (layout.size() > 6) {
    names += ", ...";
  }
  throw py::value_error(fmt::format("{}: {} values; the spec has {} slots, in this order: {}", what,
                                    got, layout.size(), names));
}

template <class T>
void copy_elements(const py::array& a, const ObservationLayout& layout,
                   std::vector<std::int32_t>& out, const char* what) {
  const auto* base = static_cast<const char*>(a.data());
  const py::ssize_t stride = a.strides(0);
  for (std::size_t s = 0; s < out.size(); ++s) {
    T value;
    std::memcpy(&value, base + static_cast<py::ssize_t>(s) * stride, sizeof(T));
    const auto v = static_cast<long long>(value);
    if constexpr (std::is_unsigned_v<T> && sizeof(T) == 8) {
      if (value > static_cast<T>(std::numeric_limits<long long>::max())) {
        out_of_domain(layout, s, std::numeric_limits<long long>::max(), what);
      }
    }
    check_value(layout, s, v, what);
    out[s] = static_cast<std::int32_t>(v);
  }
}

void read_array(const py::array& a, const ObservationLayout& layout, std::vector<std::int32_t>& out,
                const char* what) {
  if (a.ndim() != 1) {
    throw py::value_error(
        fmt::format("{}: expected a 1-D array of {} slot values, not {} dimensions", what,
                    layout.size(), a.ndim()));
  }
  if (static_cast<std::size_t>(a.shape(0)) != layout.size()) {
    wrong_length(layout, static_cast<std::size_t>(a.shape(0)), what);
  }
  const py::dtype dtype = a.dtype();
  const char kind = dtype.kind();
  const auto size = dtype.itemsize();
  if (kind == 'b') {
    copy_elements<std::uint8_t>(a, layout, out, what);
  } else if (kind == 'i' && size == 4) {
    copy_elements<std::int32_t>(a, layout, out, what);
  } else if (kind == 'i' && size == 8) {
    copy_elements<std::int64_t>(a, layout, out, what);
  } else if (kind == 'i' && size == 2) {
    copy_elements<std::int16_t>(a, layout, out, what);
  } else if (kind == 'i' && size == 1) {
    copy_elements<std::int8_t>(a, layout, out, what);
  } else if (kind == 'u' && size == 1) {
    copy_elements<std::uint8_t>(a, layout, out, what);
  } else if (kind == 'u' && size == 2) {
    copy_elements<std::uint16_t>(a, layout, out, what);
  } else if (kind == 'u' && size == 4) {
    copy_elements<std::uint32_t>(a, layout, out, what);
  } else if (kind == 'u' && size == 8) {
    copy_elements<std::uint64_t>(a, layout, out, what);
  } else {
    throw py::type_error(fmt::format(
        "{}: an array of dtype {}; observations are integers (int32, or any integer or bool "
        "dtype)",
        what, std::string(py::str(static_cast<const py::handle&>(dtype)))));
  }
}

// Python's bools, ints, numpy integer and bool scalars and 0-d integer or bool arrays: what
// a one-slot spec takes as its observation.
bool is_integer_scalar(py::handle obs) {
  if (PyLong_Check(obs.ptr())) {
    return true;
  }
  if (py::isinstance<py::array>(obs)) {
    const auto a = py::reinterpret_borrow<py::array>(obs);
    const char kind = a.dtype().kind();
    return a.ndim() == 0 && (kind == 'i' || kind == 'u' || kind == 'b');
  }
  // numpy's scalar types (np.int64(3), np.bool_(True)) are not arrays but numpy.generic.
  static const py::handle numpy_integer =
      py::object(py::module_::import("numpy").attr("integer")).release();
  static const py::handle numpy_bool =
      py::object(py::module_::import("numpy").attr("bool_")).release();
  return py::isinstance(obs, numpy_integer) || py::isinstance(obs, numpy_bool);
}

std::int32_t scalar_value(py::handle obs, const ObservationLayout& layout, const char* what) {
  // A 0-d array or a numpy scalar becomes a Python int (or bool) first, through numpy's item().
  const py::object value = PyLong_Check(obs.ptr()) ? py::reinterpret_borrow<py::object>(obs)
                                                   : py::object(obs.attr("item")());
  int overflow = 0;
  const long long v = PyLong_AsLongLongAndOverflow(value.ptr(), &overflow);
  if (v == -1 && PyErr_Occurred()) {
    throw py::error_already_set();
  }
  if (overflow != 0) {
    out_of_domain(layout, 0,
                  overflow > 0 ? std::numeric_limits<long long>::max()
                               : std::numeric_limits<long long>::min(),
                  what);
  }
  check_value(layout, 0, v, what);
  return static_cast<std::int32_t>(v);
}
}  // namespace

void read_observation(py::handle obs, const ObservationLayout& layout,
                      std::vector<std::int32_t>& out, const char* what) {
  out.resize(layout.size());
  if (is_integer_scalar(obs)) {
    // Gymnasium's Discrete observation: for a one-slot spec the slot's value itself.
    if (layout.size() != 1) {
      throw py::type_error(fmt::format(
          "{}: {} is a single integer, which only a spec of one slot takes as its observation; "
          "this spec has {} slots ({}{}): pass a 1-D array or a sequence of {} ints",
          what, std::string(py::repr(obs)), layout.size(), layout[0].name,
          layout.size() > 1 ? ", ..." : "", layout.size()));
    }
    out[0] = scalar_value(obs, layout, what);
    return;
  }
  if (py::isinstance<py::array>(obs)) {
    read_array(py::reinterpret_borrow<py::array>(obs), layout, out, what);
    return;
  }
  if (!PySequence_Check(obs.ptr()) || py::isinstance<py::str>(obs) ||
      py::isinstance<py::bytes>(obs)) {
    throw py::type_error(fmt::format(
        "{}: expected a numpy array or a sequence of {} ints in the spec's slot order, not {}",
        what, layout.size(), type_name(obs)));
  }
  const py::sequence seq = py::reinterpret_borrow<py::sequence>(obs);
  const auto n = static_cast<std::size_t>(py::len(seq));
  if (n != layout.size()) {
    wrong_length(layout, n, what);
  }
  // numpy's bool scalars are not ints (NumPy deprecates reading them as indices).
  // Released: a static object would be decremented after the interpreter is gone.
  static const py::handle numpy_bool =
      py::object(py::module_::import("numpy").attr("bool_")).release();
  for (std::size_t s = 0; s < n; ++s) {
    const py::object item = seq[s];
    if (!PyLong_Check(item.ptr()) && py::isinstance(item, numpy_bool)) {
      out[s] = PyObject_IsTrue(item.ptr()) == 1 ? 1 : 0;
      check_value(layout, s, out[s], what);
      continue;
    }
    // Floats are refused, even integral ones: a float in an observation is a caller's bug.
    if (PyFloat_Check(item.ptr()) || !PyIndex_Check(item.ptr())) {
      throw py::type_error(fmt::format("{}[{}] ({}): {} is a {}; observations are integers", what,
                                       s, layout[s].name, std::string(py::repr(item)),
                                       type_name(item)));
    }
    int overflow = 0;
    const py::object index = py::reinterpret_steal<py::object>(PyNumber_Index(item.ptr()));
    if (!index) {
      throw py::error_already_set();
    }
    const long long value = PyLong_AsLongLongAndOverflow(index.ptr(), &overflow);
    if (overflow != 0) {
      out_of_domain(layout, s,
                    overflow > 0 ? std::numeric_limits<long long>::max()
                                 : std::numeric_limits<long long>::min(),
                    what);
    }
    check_value(layout, s, value, what);
    out[s] = static_cast<std::int32_t>(value);
  }
}

py::object observation_array(std::span<const std::int32_t> observation) {
  // Straight from numpy's C API: pybind11's array_t constructor builds shape and strides in
  // heap vectors, a measurable part of a step from Python (570 -> 500 ns a fruit step).
  const auto& api = py::detail::npy_api::get();
  const auto size = static_cast<Py_intptr_t>(observation.size());
  // The descriptor's reference is stolen by PyArray_NewFromDescr, even when it fails.
  PyObject* array =
      api.PyArray_NewFromDescr_(api.PyArray_Type_, api.PyArray_DescrFromType_(api.NPY_INT32_), 1,
                                &size, nullptr, nullptr, 0, nullptr);
  if (array == nullptr) {
    throw py::error_already_set();
  }
  std::memcpy(py::detail::array_proxy(array)->data, observation.data(),
              observation.size() * sizeof(std::int32_t));
  return py::reinterpret_steal<py::object>(array);
}

}  // namespace rewardc::python
