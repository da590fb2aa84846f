#include "state/state.hpp"

namespace lab {

size_t History::define(const std::string& name, const std::string& unit, const std::string& description) {
  for (size_t i = 0; i < columns.size(); ++i)
    if (columns[i].name == name) return i;
  Column c{name, unit, description, std::vector<double>(rows(), 0.0)};
  columns.push_back(std::move(c));
  return columns.size() - 1;
}

std::vector<double>* History::find(const std::string& name) {
  for (auto& c : columns)
    if (c.name == name) return &c.values;
  return nullptr;
}

const std::vector<double>* History::find(const std::string& name) const {
  for (const auto& c : columns)
    if (c.name == name) return &c.values;
  return nullptr;
}

}  // namespace lab
