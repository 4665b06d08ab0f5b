#pragma once
// Private: the estimator's configuration reader on an already parsed TOML document, so the
// code that also parses other top-level sections ([can], read by the pipeline) can parse the
// file once and hand each area its table. The root reader skips [can].
#include <toml++/toml.h>

#include <string>

#include "tyrefric/estimator/config.hpp"

namespace tyrefric::estimator::detail {

// The parsed document of a configuration file (syntax errors become ConfigError).
toml::table read_config_document(const std::string& path);
// The file's text (for EstimatorConfig::document), or "" if it cannot be read.
std::string read_text(const std::string& path);

// Validates `root` and builds the estimator configuration; `source` is kept for messages.
// [can] (if present) is left to the pipeline.
EstimatorConfig config_from_document(const toml::table& root, std::string source);

}  // namespace tyrefric::estimator::detail
