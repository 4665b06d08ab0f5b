#pragma once
// Private: the pipeline's configuration reader on an already parsed TOML document (tests edit
// a parsed document and validate it here).
#include <toml++/toml.h>

#include <string>

#include "tyrefric/pipeline/config.hpp"

namespace tyrefric::pipeline::detail {

PipelineConfig config_from_document(const toml::table& root, std::string source, const std::string& dbc_directory);

}  // namespace tyrefric::pipeline::detail
