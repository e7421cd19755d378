// The "parameterization" object of a project file as JSON. Private to
// src/offline (project_read.cpp, project_write.cpp) so that the public
// headers carry no JSON library; the typed side is
// fatgraph/offline/parameter_settings.h.
#pragma once

#include <nlohmann/json.hpp>

#include "fatgraph/core/error.h"
#include "fatgraph/offline/parameter_settings.h"

namespace fg {

// Reads the object into `out` (reset first) with every check of
// validate_parameter_settings; the error names the field
// ("parameterization.edges[1].grid: expected ..."). `fat_edges`: how many
// the project has.
Status parse_parameter_settings(const nlohmann::json& json, int fat_edges, ParameterSettings& out);

// The object as the project file keeps it; parse_parameter_settings reads it
// back to the same settings.
nlohmann::json parameter_settings_json(const ParameterSettings& settings);

}  // namespace fg
