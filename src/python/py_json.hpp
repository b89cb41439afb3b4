#pragma once
// Python objects <-> JSON documents (scenarios, overrides, summaries). numpy scalars and arrays are
// accepted as values (via .item() / .tolist()).
#include <pybind11/pybind11.h>

#include <nlohmann/json.hpp>

namespace flockbox::python {

/// Throws pybind11::type_error naming `where` for an object JSON cannot hold.
nlohmann::json to_json(pybind11::handle o, const std::string& where);
pybind11::object from_json(const nlohmann::json& j);

}  // namespace flockbox::python
