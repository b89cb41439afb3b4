#pragma once
// NumPy arrays in and out of the bindings.
#include <pybind11/numpy.h>

#include <cmath>
#include <string>
#include <vector>

namespace flockbox::python {

using DoubleArray = pybind11::array_t<double, pybind11::array::c_style | pybind11::array::forcecast>;

/// A fresh array of `shape`, filled by fill(T* data).
template <class T, class F>
pybind11::array_t<T> make_array(std::vector<pybind11::ssize_t> shape, F&& fill) {
  pybind11::array_t<T> a(shape);
  fill(a.mutable_data());
  return a;
}

/// Checks a command array: `shape` exactly, finite values. Throws ValueError naming `what`.
inline DoubleArray checked_commands(pybind11::handle obj, std::vector<pybind11::ssize_t> shape, const std::string& what) {
  DoubleArray a = DoubleArray::ensure(obj);
  if (!a) throw pybind11::value_error(what + ": not convertible to a float64 array");
  auto shape_str = [](const auto& s, auto ndim) {
    std::string r = "(";
    for (decltype(ndim) k = 0; k < ndim; ++k) r += std::to_string(s[k]) + (k + 1 < ndim ? ", " : "");
    return r + ")";
  };
  bool ok = a.ndim() == static_cast<pybind11::ssize_t>(shape.size());
  for (size_t k = 0; ok && k < shape.size(); ++k) ok = a.shape(static_cast<pybind11::ssize_t>(k)) == shape[k];
  if (!ok)
    throw pybind11::value_error(what + ": shape " + shape_str(a.shape(), a.ndim()) + ", need " +
                                shape_str(shape, shape.size()) + " (v m/s, omega rad/s per agent)");
  for (pybind11::ssize_t k = 0; k < a.size(); ++k)
    if (!std::isfinite(a.data()[k])) throw pybind11::value_error(what + ": non-finite value at flat index " + std::to_string(k));
  return a;
}

}  // namespace flockbox::python
