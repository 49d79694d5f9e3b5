// The batch arguments of rewardc.Agent's lane forms (act, greedy, q_values and observe on K
// rows): read and checked whole before the agent sees any of them, with errors that name the
// argument and the row, so that a bad batch leaves the agent as it was.
#pragma once

#include <cstdint>
#include <cstring>
#include <limits>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <pybind11/numpy.h>

#include "python_module.hpp"

namespace rewardc::python {

namespace batch_detail {

inline std::string type_name(py::handle h) {
  return py::str(py::type::of(h).attr("__name__"));
}

inline std::string dtype_name(const py::array& a) {
  return py::str(static_cast<const py::handle&>(a.dtype()));
}

template <class T>
void copy_rows(const py::array& a, const ObservationLayout& layout, std::int32_t* out,
               const char* what) {
  const auto* base = static_cast<const char*>(a.data());
  const py::ssize_t rows = a.shape(0);
  const std::size_t slots = layout.size();
  for (py::ssize_t k = 0; k < rows; ++k) {
    for (std::size_t s = 0; s < slots; ++s) {
      T value;
      std::memcpy(&value, base + k * a.strides(0) + static_cast<py::ssize_t>(s) * a.strides(1),
                  sizeof(T));
      long long v = 0;
      if constexpr (std::is_unsigned_v<T> && sizeof(T) == 8) {
        v = value > static_cast<T>(std::numeric_limits<long long>::max())
                ? std::numeric_limits<long long>::max()
                : static_cast<long long>(value);
      } else {
        v = static_cast<long long>(value);
      }
      const SensorLayout& slot = layout[s];
      if (v < slot.lowest || v > std::int64_t{slot.lowest} + slot.values - 1) [[unlikely]] {
        throw py::value_error(
            fmt::format("{}[{}][{}] ({}): {} is outside the slot's domain {} .. {}", what, k, s,
                        slot.name, v, slot.lowest, std::int64_t{slot.lowest} + slot.values - 1));
      }
      out[static_cast<std::size_t>(k) * slots + s] = static_cast<std::int32_t>(v);
    }
  }
}

}  // namespace batch_detail

// Whether obs is a batch of observations: a numpy array of 2 dimensions (or more), or a list or
// tuple whose first element is itself a row (a list, tuple or array).
inline bool is_batch(py::handle obs) {
  if (py::isinstance<py::array>(obs)) {
    // More dimensions than two are a batch too, for read_batch's error to say what it takes.
    return py::reinterpret_borrow<py::array>(obs).ndim() >= 2;
  }
  if ((PyList_Check(obs.ptr()) || PyTuple_Check(obs.ptr())) && py::len(obs) > 0) {
    const py::object first = py::reinterpret_borrow<py::sequence>(obs)[0];
    return py::isinstance<py::array>(first) || PyList_Check(first.ptr()) ||
           PyTuple_Check(first.ptr());
  }
  return false;
}

// A batch of observations into `out`, row-major (rows x slots); the rows. Each row as
// read_observation checks one: TypeError for a wrong type or dtype (a float, or a row of
// another type than its neighbours'), ValueError for a wrong length or a value out of its slot's
// domain, naming the argument and the row (`obs[2][1] (y): 7 is outside ...`).
inline std::size_t read_batch(py::handle obs, const ObservationLayout& layout,
                              std::vector<std::int32_t>& out, const char* what) {
  using namespace batch_detail;
  const std::size_t slots = layout.size();
  if (py::isinstance<py::array>(obs)) {
    const auto a = py::reinterpret_borrow<py::array>(obs);
    if (a.ndim() != 2) {
      throw py::value_error(
          fmt::format("{}: expected a 2-D array of rows of {} slot values, not {} dimensions", what,
                      slots, a.ndim()));
    }
    if (static_cast<std::size_t>(a.shape(1)) != slots) {
      throw py::value_error(
          fmt::format("{}: rows of {} values; the spec has {} slots", what, a.shape(1), slots));
    }
    const auto rows = static_cast<std::size_t>(a.shape(0));
    out.resize(rows * slots);
    const char kind = a.dtype().kind();
    const auto size = a.dtype().itemsize();
    std::int32_t* o = out.data();
    if (kind == 'b' || (kind == 'u' && size == 1)) {
      copy_rows<std::uint8_t>(a, layout, o, what);
    } else if (kind == 'i' && size == 1) {
      copy_rows<std::int8_t>(a, layout, o, what);
    } else if (kind == 'i' && size == 2) {
      copy_rows<std::int16_t>(a, layout, o, what);
    } else if (kind == 'i' && size == 4) {
      copy_rows<std::int32_t>(a, layout, o, what);
    } else if (kind == 'i' && size == 8) {
      copy_rows<std::int64_t>(a, layout, o, what);
    } else if (kind == 'u' && size == 2) {
      copy_rows<std::uint16_t>(a, layout, o, what);
    } else if (kind == 'u' && size == 4) {
      copy_rows<std::uint32_t>(a, layout, o, what);
    } else if (kind == 'u' && size == 8) {
      copy_rows<std::uint64_t>(a, layout, o, what);
    } else {
      throw py::type_error(fmt::format(
          "{}: an array of dtype {}; observations are integers (int32, or any integer or bool "
          "dtype)",
          what, dtype_name(a)));
    }
    return rows;
  }
  if (!PyList_Check(obs.ptr()) && !PyTuple_Check(obs.ptr())) {
    throw py::type_error(
        fmt::format("{}: expected a 2-D numpy array or a list of rows of {} ints, not {}", what,
                    slots, type_name(obs)));
  }
  const auto seq = py::reinterpret_borrow<py::sequence>(obs);
  const std::size_t rows = py::len(seq);
  out.resize(rows * slots);
  std::vector<std::int32_t> row;
  std::string kind_of_first;
  for (std::size_t k = 0; k < rows; ++k) {
    const py::object r = seq[k];
    const std::string name = fmt::format("{}[{}]", what, k);
    // Rows of one batch are of one kind: an array among lists is a caller's mix-up.
    const std::string kind =
        py::isinstance<py::array>(r)
            ? fmt::format("an array of dtype {}", dtype_name(py::reinterpret_borrow<py::array>(r)))
            : type_name(r);
    if (k == 0) {
      kind_of_first = kind;
    } else if (kind != kind_of_first) {
      throw py::type_error(
          fmt::format("{}: {}, and {}[0] is {}; the rows of a batch are of one "
                      "type (pass a 2-D numpy array)",
                      name, kind, what, kind_of_first));
    }
    read_observation(r, layout, row, name.c_str());
    std::memcpy(out.data() + k * slots, row.data(), slots * sizeof(std::int32_t));
  }
  return rows;
}

// K actions (a 1-D integer array or a sequence of ints), each in 0 .. count-1.
inline std::vector<std::int32_t> read_actions(py::handle action, std::size_t rows,
                                              std::int32_t count,
                                              std::span<const std::string_view> names,
                                              const char* rows_of) {
  using namespace batch_detail;
  std::vector<std::int32_t> out(rows);
  auto check = [&](std::size_t k, long long a) {
    if (a < 0 || a >= count) {
      throw py::value_error(fmt::format("action[{}]: {} is not in 0 .. {} ({})", k, a, count - 1,
                                        fmt::join(names, ", ")));
    }
    out[k] = static_cast<std::int32_t>(a);
  };
  if (py::isinstance<py::array>(action)) {
    const auto a = py::reinterpret_borrow<py::array>(action);
    if (a.dtype().kind() != 'i' && a.dtype().kind() != 'u') {
      throw py::type_error(
          fmt::format("action: an array of dtype {}; actions are integers", dtype_name(a)));
    }
    if (a.ndim() != 1 || static_cast<std::size_t>(a.shape(0)) != rows) {
      throw py::value_error(
          fmt::format("action: shape ({}); expected ({},), one action per row of {}",
                      fmt::join(std::span(a.shape(), std::size_t(a.ndim())), ", "), rows, rows_of));
    }
    if (a.dtype().kind() == 'u' && a.itemsize() == 8) {
      const auto u = py::array_t<std::uint64_t>::ensure(a);
      for (std::size_t k = 0; k < rows; ++k) {
        check(k, u.at(static_cast<py::ssize_t>(k)) > std::uint64_t(count)
                     ? std::numeric_limits<long long>::max()
                     : static_cast<long long>(u.at(static_cast<py::ssize_t>(k))));
      }
    } else {
      const auto i = py::array_t<long long>::ensure(a);
      for (std::size_t k = 0; k < rows; ++k) {
        check(k, i.at(static_cast<py::ssize_t>(k)));
      }
    }
    return out;
  }
  if (!PyList_Check(action.ptr()) && !PyTuple_Check(action.ptr())) {
    throw py::type_error(
        fmt::format("action: {} is a {}; with a batch of {} rows, action is an array of {} ints",
                    std::string(py::repr(action)), type_name(action), rows_of, rows));
  }
  const auto seq = py::reinterpret_borrow<py::sequence>(action);
  if (py::len(seq) != rows) {
    throw py::value_error(fmt::format("action: {} actions; expected {}, one per row of {}",
                                      py::len(seq), rows, rows_of));
  }
  for (std::size_t k = 0; k < rows; ++k) {
    const py::object item = seq[k];
    if (PyFloat_Check(item.ptr()) || PyBool_Check(item.ptr()) || !PyIndex_Check(item.ptr())) {
      throw py::type_error(fmt::format("action[{}]: {} is a {}; an action is an int", k,
                                       std::string(py::repr(item)), type_name(item)));
    }
    int overflow = 0;
    const py::object index = py::reinterpret_steal<py::object>(PyNumber_Index(item.ptr()));
    const long long a = PyLong_AsLongLongAndOverflow(index.ptr(), &overflow);
    check(k, overflow != 0 ? -1 : a);
  }
  return out;
}

// One flag for each of K rows: a bool (numpy's too) for every row, or K of them (a bool array or
// a sequence of bools).
inline std::vector<std::uint8_t> read_flags(py::handle flags, std::size_t rows, const char* what) {
  using namespace batch_detail;
  static const py::handle numpy_bool =
      py::object(py::module_::import("numpy").attr("bool_")).release();
  auto is_bool = [](py::handle h) {
    return PyBool_Check(h.ptr()) || py::isinstance(h, numpy_bool);
  };
  if (is_bool(flags)) {
    return std::vector<std::uint8_t>(rows, PyObject_IsTrue(flags.ptr()) == 1 ? 1 : 0);
  }
  std::vector<std::uint8_t> out(rows);
  if (py::isinstance<py::array>(flags)) {
    const auto a = py::reinterpret_borrow<py::array>(flags);
    if (a.dtype().kind() != 'b') {
      throw py::type_error(
          fmt::format("{}: an array of dtype {}; expected bools", what, dtype_name(a)));
    }
    if (a.ndim() != 1 || static_cast<std::size_t>(a.shape(0)) != rows) {
      throw py::value_error(fmt::format("{}: {} flags; expected {}, one per row", what,
                                        a.ndim() == 1 ? a.shape(0) : a.size(), rows));
    }
    const auto* base = static_cast<const char*>(a.data());
    for (std::size_t k = 0; k < rows; ++k) {
      out[k] = base[static_cast<py::ssize_t>(k) * a.strides(0)] != 0 ? 1 : 0;
    }
    return out;
  }
  if (!PyList_Check(flags.ptr()) && !PyTuple_Check(flags.ptr())) {
    throw py::type_error(fmt::format("{}: {} is a {}; expected a bool or {} bools", what,
                                     std::string(py::repr(flags)), type_name(flags), rows));
  }
  const auto seq = py::reinterpret_borrow<py::sequence>(flags);
  if (py::len(seq) != rows) {
    throw py::value_error(
        fmt::format("{}: {} flags; expected {}, one per row", what, py::len(seq), rows));
  }
  for (std::size_t k = 0; k < rows; ++k) {
    const py::object item = seq[k];
    if (!is_bool(item)) {
      throw py::type_error(fmt::format("{}[{}]: {} is a {}; expected a bool", what, k,
                                       std::string(py::repr(item)), type_name(item)));
    }
    out[k] = PyObject_IsTrue(item.ptr()) == 1 ? 1 : 0;
  }
  return out;
}

}  // namespace rewardc::python
