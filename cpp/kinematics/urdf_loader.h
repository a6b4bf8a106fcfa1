// Reading a URDF with urdfdom, turning urdfdom's console messages into exceptions that name the
// file and the problem (urdfdom itself only returns null and prints to stderr).
#pragma once

#include <string>
#include <urdf_model/model.h>
#include <urdf_world/types.h>

namespace baxter::kinematics {

// Parses the URDF file at `path`. Throws std::invalid_argument when the file cannot be read
// ("URDF file '<path>' cannot be read: <reason>") or is malformed ("URDF file '<path>' is
// malformed: <urdfdom's messages>").
urdf::ModelInterfaceSharedPtr load_urdf_file(const std::string& path);

// Parses URDF text; `source` names it in error messages (a path, or e.g. "<string>").
urdf::ModelInterfaceSharedPtr load_urdf_string(const std::string& xml, const std::string& source);

}  // namespace baxter::kinematics
