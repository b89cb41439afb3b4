#pragma once
// NumPy arrays in and out of the bindings.
#include <pybind11/numpy.h>

#include <algorithm>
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
  if (!a) throw pybind11::type_error(what + ": a " + std::string(Py_TYPE(obj.ptr())->tp_name) + " is not convertible to a float64 array");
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

#include <chrono>

namespace flockbox::python {

/// Runs `steps` steps as run(c) calls of c steps each, without the GIL, and between calls takes the GIL
/// back to run Python's signal handlers (Ctrl-C: KeyboardInterrupt) so a long call can be stopped at a
/// step boundary. c starts at 1 and doubles while a call takes under ~50 ms: a few checks per second.
template <class F>
void run_interruptible(long steps, F&& run) {
  using clock = std::chrono::steady_clock;
  long chunk = 1;
  pybind11::gil_scoped_release nogil;
  for (long done = 0; done < steps;) {
    const long c = std::min(chunk, steps - done);
    const auto t0 = clock::now();
    run(c);
    done += c;
    if (clock::now() - t0 < std::chrono::milliseconds(50)) chunk *= 2;
    if (done < steps) {
      pybind11::gil_scoped_acquire gil;
      if (PyErr_CheckSignals() != 0) throw pybind11::error_already_set();
    }
  }
}

}  // namespace flockbox::python
