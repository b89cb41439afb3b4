#pragma once
// Argument checks that name the argument and the type in one line. pybind11's own "incompatible
// function arguments" error prints every argument's repr (whole arrays), so the entry points take
// py::object / *args / **kwargs and check here instead.
#include <pybind11/numpy.h>

#include <initializer_list>
#include <string>

namespace flockbox::python {

/// "float", "numpy.ndarray of shape (3, 2), dtype float64", "numpy.int64": never a whole repr.
inline std::string type_text(pybind11::handle v) {
  std::string t = Py_TYPE(v.ptr())->tp_name;
  if (pybind11::isinstance<pybind11::array>(v)) {
    const auto a = pybind11::reinterpret_borrow<pybind11::array>(v);
    t += " of shape (";
    for (pybind11::ssize_t k = 0; k < a.ndim(); ++k) t += std::to_string(a.shape(k)) + (k + 1 < a.ndim() ? ", " : "");
    t += std::string(a.ndim() == 1 ? ",)" : ")") + ", dtype " + std::string(pybind11::str(a.dtype()));
  }
  return t;
}

/// "= 1.5 (float)" for a short scalar, "(numpy.ndarray of shape ...)" for anything whose repr is long.
inline std::string value_text(pybind11::handle v) {
  if (!pybind11::isinstance<pybind11::array>(v)) {
    const std::string r = pybind11::repr(v);
    if (r.size() <= 40 && r.find('\n') == std::string::npos) return "= " + r + " (" + type_text(v) + ")";
  }
  return "(" + type_text(v) + ")";
}

/// An int (or anything with __index__, not a bool) >= min, else TypeError / ValueError "<what> = ...".
inline long count_arg(pybind11::handle v, const std::string& what, long min) {
  if (PyBool_Check(v.ptr()) || !PyIndex_Check(v.ptr()))
    throw pybind11::type_error(what + " " + value_text(v) + ": need an int >= " + std::to_string(min));
  const long k = pybind11::int_(pybind11::reinterpret_borrow<pybind11::object>(v)).cast<long>();
  if (k < min) throw pybind11::value_error(what + " = " + std::to_string(k) + ", need >= " + std::to_string(min));
  return k;
}

/// Refuses extra positional and unknown keyword arguments of `fn` with one line: which one, its type,
/// and the arguments `fn` takes (`names`, the keyword-only ones after the positional ones).
inline void no_extra_args(const std::string& fn, const pybind11::args& args, const pybind11::kwargs& kwargs,
                          std::initializer_list<const char*> names, size_t positional) {
  std::string all;
  for (const char* n : names) all += std::string(all.empty() ? "" : ", ") + n;
  if (!args.empty())
    throw pybind11::type_error(fn + ": positional argument " + std::to_string(positional + 1) + " " + value_text(args[0]) +
                               " is not taken: it takes " + std::to_string(positional) +
                               " positional argument(s); the others are keywords (" + all + ")");
  for (auto kv : kwargs)
    throw pybind11::type_error(fn + ": unknown keyword argument '" + std::string(pybind11::str(kv.first)) + "' " +
                               value_text(kv.second) + " (allowed: " + all + ")");
}

}  // namespace flockbox::python
