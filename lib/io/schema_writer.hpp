// Writing datasets and attributes through a compiled-in schema, so units and
// descriptions in a file are those of its documentation
// (data-schema/NAME-v1.schema): the one way every output file is written.
#pragma once
#include <string>
#include <vector>

#include "io/h5.hpp"
#include "io/schema.hpp"

namespace lab {

class SchemaWriter {
 public:
  SchemaWriter(H5Writer& w, const Schema& sc) : w_(w), sc_(sc) {}

  // Prepended to every object path: "" for the root, "/snapshots/0001" for
  // a group holding a copy of the root layout.
  std::string prefix;

  // Dataset `p` (a schema path, "/pores/radius") with the schema's unit and description.
  template <class T>
  void put(const std::string& p, const std::vector<T>& data, const std::vector<size_t>& dims) {
    put_at(p, p, data, dims);
  }

  // Attribute `p` ("/@r_mean", "/walls@servo_gain"), plus `<name>_unit` unless dimensionless ("-").
  template <class T>
  void put_attr(const std::string& p, const T& value) {
    const std::string& object = sc_.at(p).object;  // the root "/" of a prefixed copy is the prefix itself
    put_attr_at(prefix.empty() || object != "/" ? object : std::string(), p, value);
  }

  // An array attribute (a tensor: dims {3, 3}).
  void put_attr(const std::string& p, const std::vector<double>& values, const std::vector<size_t>& dims) {
    const SchemaEntry& e = sc_.at(p);
    const std::string object = prefix + (prefix.empty() || e.object != "/" ? e.object : std::string());
    w_.attr(object, e.attribute, values, dims);
    if (e.unit != "-") w_.attr(object, e.attribute + "_unit", e.unit);
  }

  // The same for an object that shares the layout of a documented one
  // (`/axis_y/h` written with the entry of `/axis_x/h`): entry `p` at `where`.
  template <class T>
  void put_at(const std::string& where, const std::string& p, const std::vector<T>& data,
              const std::vector<size_t>& dims) {
    const SchemaEntry& e = sc_.at(p);
    w_.write(prefix + where, data, dims, e.unit, e.description);
  }
  template <class T>
  void put_attr_at(const std::string& object, const std::string& p, const T& value) {
    const SchemaEntry& e = sc_.at(p);
    w_.attr(prefix + object, e.attribute, value);
    if (e.unit != "-") w_.attr(prefix + object, e.attribute + "_unit", e.unit);
  }

  H5Writer& writer() { return w_; }
  const Schema& schema() const { return sc_; }

 private:
  H5Writer& w_;
  const Schema& sc_;
};

}  // namespace lab
