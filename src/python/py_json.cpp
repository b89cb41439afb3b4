#include "python/py_json.hpp"

#include <string>

namespace py = pybind11;

namespace flockbox::python {

nlohmann::json to_json(py::handle o, const std::string& where) {
  if (o.is_none()) return nullptr;
  if (py::isinstance<py::bool_>(o)) return o.cast<bool>();
  if (py::isinstance<py::int_>(o)) {
    if (o.attr("__lt__")(0).cast<bool>()) return o.cast<long long>();
    return o.cast<unsigned long long>();
  }
  if (py::isinstance<py::float_>(o)) return o.cast<double>();
  if (py::isinstance<py::str>(o)) return o.cast<std::string>();
  if (py::isinstance<py::dict>(o)) {
    nlohmann::json j = nlohmann::json::object();
    for (auto kv : o.cast<py::dict>()) {
      const std::string key = py::str(kv.first);
      j[key] = to_json(kv.second, where + "." + key);
    }
    return j;
  }
  if (py::isinstance<py::list>(o) || py::isinstance<py::tuple>(o)) {
    nlohmann::json j = nlohmann::json::array();
    size_t k = 0;
    for (auto item : o) j.push_back(to_json(item, where + "[" + std::to_string(k++) + "]"));
    return j;
  }
  if (py::hasattr(o, "tolist")) return to_json(o.attr("tolist")(), where);  // numpy arrays and scalars
  throw py::type_error(where + ": a " + std::string(py::str(o.get_type().attr("__name__"))) +
                       " cannot be a scenario value (use None, bool, int, float, str, list or dict)");
}

py::object from_json(const nlohmann::json& j) {
  switch (j.type()) {
    case nlohmann::json::value_t::null: return py::none();
    case nlohmann::json::value_t::boolean: return py::bool_(j.get<bool>());
    case nlohmann::json::value_t::number_integer: return py::int_(j.get<long long>());
    case nlohmann::json::value_t::number_unsigned: return py::int_(j.get<unsigned long long>());
    case nlohmann::json::value_t::number_float: return py::float_(j.get<double>());
    case nlohmann::json::value_t::string: return py::str(j.get<std::string>());
    case nlohmann::json::value_t::array: {
      py::list l;
      for (const auto& x : j) l.append(from_json(x));
      return l;
    }
    case nlohmann::json::value_t::object: {
      py::dict d;
      for (const auto& [k, v] : j.items()) d[py::str(k)] = from_json(v);
      return d;
    }
    default: return py::none();
  }
}

}  // namespace flockbox::python
