// Writes a Model as an OpenSim 4 .osim file (Version 40000) with standard
// elements only, so OpenSim opens it: bodies with their offset frames and wrap
// objects, every joint with coordinates as a CustomJoint (its SpatialTransform
// as the model holds it) and every other as a WeldJoint, coordinate coupler
// constraints, and the muscles as the class they were read as. Numbers are
// written in the shortest form that reads back to the same double, so reading
// the file back gives the same model to the last bit in the quantities the
// statics use (lengths, moment arms, gravity forces).
#pragma once
#include <string>

#include <trunkfes/model/model.hpp>

namespace trunkfes {

// `credits` goes in the model's <credits> element (where the model came from), `publications`
// (when not empty) in its <publications>. Orientation angles below 1e-15 rad are written as 0.
// A RigidTendonMuscle is written with a zero passive force-length curve, as trunkfes models it.
std::string osim_text(const Model& model, const std::string& credits, const std::string& publications = "");

// Atomic (temporary file, then rename); throws OutputError naming the path.
void write_osim_file(const Model& model, const std::string& path, const std::string& credits,
                     const std::string& publications = "");

}  // namespace trunkfes
