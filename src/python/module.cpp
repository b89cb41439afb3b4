// The `flockbox` Python module (docs/python.md): the C++ simulator's scenarios, step, safety
// filters, renderer and run folders, with state as NumPy arrays.
#include <pybind11/pybind11.h>

#include "python/bindings.hpp"

PYBIND11_MODULE(_flockbox, m) {
  m.doc() = "flockbox: collision-free source seeking and flocking with connectivity preservation (Box2D), from Python.";
  m.attr("__version__") = FLOCKBOX_VERSION;
  flockbox::python::bind_scenario(m);
  flockbox::python::bind_simulation(m);
  flockbox::python::bind_batch(m);
  flockbox::python::bind_run(m);
  flockbox::python::bind_safety(m);
}
