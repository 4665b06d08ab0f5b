#pragma once
// Private helper for every area's configuration parsing (not installed): reads one TOML
// table, validates each value as it is taken, names the full key path in every error,
// and rejects keys nobody took (finish()). Used only at construction time.
#include <toml++/toml.h>

#include <Eigen/Core>
#include <initializer_list>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "tyrefric/config/config_error.hpp"

namespace tyrefric::config {

// Parse a TOML document; syntax errors become ConfigError naming source, line and column.
toml::table parse_file(const std::string& path);
toml::table parse_string(std::string_view text, std::string_view source_name);

class TableReader {
 public:
  // `prefix` is the dotted path of `table` in the document ("" for the root).
  TableReader(const toml::table& table, std::string prefix);

  std::string path(std::string_view key) const;  // "prefix.key"
  const std::string& prefix() const noexcept { return prefix_; }
  bool has(std::string_view key) const;
  bool holds_boolean(std::string_view key) const;  // present and a TOML boolean
  [[noreturn]] void fail(std::string_view key, const std::string& message) const;

  double number(std::string_view key);                   // required; integers accepted
  double number_or(std::string_view key, double fallback);
  double positive(std::string_view key);                 // > 0
  double positive_or(std::string_view key, double fallback);
  double number_in(std::string_view key, double lo, double hi);  // lo <= v <= hi
  double number_in_or(std::string_view key, double lo, double hi, double fallback);
  std::int64_t integer(std::string_view key);
  // An integer lo <= v <= hi; absent: fallback. A TOML float (2.5, and also 2.0) is an error.
  std::int64_t integer_in_or(std::string_view key, std::int64_t lo, std::int64_t hi, std::int64_t fallback);
  bool boolean_or(std::string_view key, bool fallback);
  std::string string(std::string_view key);
  std::string string_or(std::string_view key, std::string fallback);
  std::string choice(std::string_view key, std::initializer_list<std::string_view> allowed);
  std::string choice_or(std::string_view key, std::initializer_list<std::string_view> allowed,
                        std::string fallback);
  Eigen::Vector2d vec2(std::string_view key);
  Eigen::Vector3d vec3(std::string_view key);
  std::vector<double> numbers(std::string_view key, std::size_t min_size = 1);
  std::vector<double> strictly_increasing(std::string_view key, std::size_t min_size = 2);
  // Rows of equal length; `rows`/`cols` of 0 mean "any".
  std::vector<std::vector<double>> matrix(std::string_view key, std::size_t rows = 0, std::size_t cols = 0);

  TableReader table(std::string_view key);                 // required sub-table
  std::optional<TableReader> table_if(std::string_view key);
  // Required array of tables ([[key]] or key = [{...}, ...]); element i reads as "prefix.key[i]".
  std::vector<TableReader> tables(std::string_view key, std::size_t min_size = 1);

  // Marks a key as handled elsewhere (e.g. a section another area parses).
  void skip(std::string_view key);
  // Throws for the first key that was never taken: "<path>: unknown key".
  void finish() const;

 private:
  const toml::node* take(std::string_view key);
  const toml::node& require(std::string_view key);
  std::vector<double> number_array(std::string_view key, const toml::node& node) const;

  const toml::table* table_;
  std::string prefix_;
  std::set<std::string, std::less<>> taken_;
};

// Human-readable rendering of a value for error messages ("2 numbers", "\"abc\"", ...).
std::string describe(const toml::node& node);

}  // namespace tyrefric::config
