#include "config/table_reader.hpp"

#include <cmath>
#include <sstream>

namespace tyrefric::config {
namespace {

std::string format_number(double v) {
  std::ostringstream os;
  os.precision(12);
  os << v;
  return os.str();
}

std::string location(const toml::source_region& where) {
  std::ostringstream os;
  if (where.path) os << *where.path << ":";
  os << where.begin.line << ":" << where.begin.column;
  return os.str();
}

}  // namespace

toml::table parse_file(const std::string& path) {
  try {
    return toml::parse_file(path);
  } catch (const toml::parse_error& e) {
    throw ConfigError("", "cannot parse " + location(e.source()) + ": " + std::string(e.description()));
  }
}

toml::table parse_string(std::string_view text, std::string_view source_name) {
  try {
    return toml::parse(text, source_name);
  } catch (const toml::parse_error& e) {
    throw ConfigError("", "cannot parse " + location(e.source()) + ": " + std::string(e.description()));
  }
}

std::string describe(const toml::node& node) {
  if (const auto* a = node.as_array()) {
    return std::to_string(a->size()) + (a->size() == 1 ? " element" : " elements");
  }
  if (node.is_table()) return "a table";
  if (const auto* s = node.as_string()) return "\"" + s->get() + "\"";
  if (const auto* i = node.as_integer()) return std::to_string(i->get());
  if (const auto* f = node.as_floating_point()) return format_number(f->get());
  if (const auto* b = node.as_boolean()) return b->get() ? "true" : "false";
  return "a date/time";
}

TableReader::TableReader(const toml::table& table, std::string prefix)
    : table_(&table), prefix_(std::move(prefix)) {}

std::string TableReader::path(std::string_view key) const {
  return prefix_.empty() ? std::string(key) : prefix_ + "." + std::string(key);
}

bool TableReader::has(std::string_view key) const { return table_->contains(key); }

bool TableReader::holds_boolean(std::string_view key) const {
  const toml::node* node = table_->get(key);
  return node && node->is_boolean();
}

void TableReader::fail(std::string_view key, const std::string& message) const {
  throw ConfigError(path(key), message);
}

const toml::node* TableReader::take(std::string_view key) {
  const toml::node* node = table_->get(key);
  if (node) taken_.emplace(key);
  return node;
}

const toml::node& TableReader::require(std::string_view key) {
  const toml::node* node = take(key);
  if (!node) fail(key, "required key is missing");
  return *node;
}

void TableReader::skip(std::string_view key) { taken_.emplace(key); }

double TableReader::number(std::string_view key) {
  const toml::node& node = require(key);
  std::optional<double> v;
  if (const auto* f = node.as_floating_point()) v = f->get();
  if (const auto* i = node.as_integer()) v = static_cast<double>(i->get());
  if (!v) fail(key, "expected a number, got " + describe(node));
  if (!std::isfinite(*v)) fail(key, "expected a finite number, got " + format_number(*v));
  return *v;
}

double TableReader::number_or(std::string_view key, double fallback) {
  return has(key) ? number(key) : fallback;
}

double TableReader::positive(std::string_view key) {
  const double v = number(key);
  if (!(v > 0.0)) fail(key, "expected a number > 0, got " + format_number(v));
  return v;
}

double TableReader::positive_or(std::string_view key, double fallback) {
  return has(key) ? positive(key) : fallback;
}

double TableReader::number_in(std::string_view key, double lo, double hi) {
  const double v = number(key);
  if (!(v >= lo && v <= hi)) {
    fail(key, "expected a number in [" + format_number(lo) + ", " + format_number(hi) + "], got " +
                  format_number(v));
  }
  return v;
}

double TableReader::number_in_or(std::string_view key, double lo, double hi, double fallback) {
  return has(key) ? number_in(key, lo, hi) : fallback;
}

std::int64_t TableReader::integer(std::string_view key) {
  const toml::node& node = require(key);
  const auto* i = node.as_integer();
  if (!i) {
    // A float that happens to be whole still reads as one ("2.0"), so the message shows why.
    const auto* f = node.as_floating_point();
    const bool whole = f && std::isfinite(f->get()) && f->get() == std::floor(f->get());
    fail(key, "expected an integer, got " + describe(node) + (whole ? ".0" : ""));
  }
  return i->get();
}

std::int64_t TableReader::integer_in_or(std::string_view key, std::int64_t lo, std::int64_t hi,
                                        std::int64_t fallback) {
  if (!has(key)) return fallback;
  const std::int64_t v = integer(key);
  if (v < lo || v > hi) {
    fail(key, "expected an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " +
                  std::to_string(v));
  }
  return v;
}

bool TableReader::boolean_or(std::string_view key, bool fallback) {
  const toml::node* node = take(key);
  if (!node) return fallback;
  const auto* b = node->as_boolean();
  if (!b) fail(key, "expected true or false, got " + describe(*node));
  return b->get();
}

std::string TableReader::string(std::string_view key) {
  const toml::node& node = require(key);
  const auto* s = node.as_string();
  if (!s) fail(key, "expected a string, got " + describe(node));
  return s->get();
}

std::string TableReader::string_or(std::string_view key, std::string fallback) {
  return has(key) ? string(key) : fallback;
}

std::string TableReader::choice(std::string_view key, std::initializer_list<std::string_view> allowed) {
  const std::string v = string(key);
  std::string list;
  for (auto option : allowed) {
    if (v == option) return v;
    list += (list.empty() ? "\"" : ", \"") + std::string(option) + "\"";
  }
  fail(key, "expected one of " + list + ", got \"" + v + "\"");
}

std::string TableReader::choice_or(std::string_view key, std::initializer_list<std::string_view> allowed,
                                   std::string fallback) {
  return has(key) ? choice(key, allowed) : fallback;
}

std::vector<double> TableReader::number_array(std::string_view key, const toml::node& node) const {
  const auto* array = node.as_array();
  if (!array) fail(key, "expected an array of numbers, got " + describe(node));
  std::vector<double> out;
  out.reserve(array->size());
  for (std::size_t i = 0; i < array->size(); ++i) {
    const toml::node& item = *array->get(i);
    std::optional<double> v;
    if (const auto* f = item.as_floating_point()) v = f->get();
    if (const auto* n = item.as_integer()) v = static_cast<double>(n->get());
    if (!v || !std::isfinite(*v)) {
      fail(key, "element " + std::to_string(i) + ": expected a finite number, got " + describe(item));
    }
    out.push_back(*v);
  }
  return out;
}

Eigen::Vector2d TableReader::vec2(std::string_view key) {
  const auto v = number_array(key, require(key));
  if (v.size() != 2) fail(key, "expected 2 numbers, got " + std::to_string(v.size()));
  return {v[0], v[1]};
}

Eigen::Vector3d TableReader::vec3(std::string_view key) {
  const auto v = number_array(key, require(key));
  if (v.size() != 3) fail(key, "expected 3 numbers, got " + std::to_string(v.size()));
  return {v[0], v[1], v[2]};
}

std::vector<double> TableReader::numbers(std::string_view key, std::size_t min_size) {
  auto v = number_array(key, require(key));
  if (v.size() < min_size) {
    fail(key, "expected at least " + std::to_string(min_size) + " numbers, got " + std::to_string(v.size()));
  }
  return v;
}

std::vector<double> TableReader::strictly_increasing(std::string_view key, std::size_t min_size) {
  auto v = numbers(key, min_size);
  for (std::size_t i = 1; i < v.size(); ++i) {
    if (!(v[i] > v[i - 1])) {
      fail(key, "expected strictly increasing values, but element " + std::to_string(i) + " (" +
                    format_number(v[i]) + ") is not greater than element " + std::to_string(i - 1) + " (" +
                    format_number(v[i - 1]) + ")");
    }
  }
  return v;
}

std::vector<std::vector<double>> TableReader::matrix(std::string_view key, std::size_t rows, std::size_t cols) {
  const toml::node& node = require(key);
  const auto* array = node.as_array();
  if (!array) fail(key, "expected an array of arrays of numbers, got " + describe(node));
  if (rows != 0 && array->size() != rows) {
    fail(key, "expected " + std::to_string(rows) + " rows, got " + std::to_string(array->size()));
  }
  std::vector<std::vector<double>> out;
  for (std::size_t r = 0; r < array->size(); ++r) {
    const std::string row_key = std::string(key) + "[" + std::to_string(r) + "]";
    out.push_back(number_array(row_key, *array->get(r)));
    const std::size_t expected = cols != 0 ? cols : out.front().size();
    if (out.back().size() != expected) {
      fail(row_key, "expected " + std::to_string(expected) + " numbers, got " + std::to_string(out.back().size()));
    }
  }
  if (out.empty()) fail(key, "expected at least 1 row, got 0");
  return out;
}

TableReader TableReader::table(std::string_view key) {
  const toml::node& node = require(key);
  const auto* t = node.as_table();
  if (!t) fail(key, "expected a table, got " + describe(node));
  return TableReader(*t, path(key));
}

std::optional<TableReader> TableReader::table_if(std::string_view key) {
  if (!has(key)) return std::nullopt;
  return table(key);
}

std::vector<TableReader> TableReader::tables(std::string_view key, std::size_t min_size) {
  const toml::node& node = require(key);
  const auto* array = node.as_array();
  if (!array) fail(key, "expected an array of tables, got " + describe(node));
  if (array->size() < min_size) {
    fail(key, "expected at least " + std::to_string(min_size) + (min_size == 1 ? " table" : " tables") + ", got " +
                  std::to_string(array->size()));
  }
  std::vector<TableReader> out;
  out.reserve(array->size());
  for (std::size_t i = 0; i < array->size(); ++i) {
    const std::string element_key = std::string(key) + "[" + std::to_string(i) + "]";
    const auto* t = array->get(i)->as_table();
    if (!t) fail(element_key, "expected a table, got " + describe(*array->get(i)));
    out.emplace_back(*t, path(element_key));
  }
  return out;
}

void TableReader::finish() const {
  for (const auto& [key, node] : *table_) {
    if (!taken_.count(key.str())) throw ConfigError(path(key.str()), "unknown key");
  }
}

}  // namespace tyrefric::config
