// Camera geometry for the vision code: the models live in linux_side/geometry/camera_model.hpp
// (library reflex_geometry); this header makes them available as reflex::vision names too.
// Link reflex_geometry when including it.
#pragma once

#include "linux_side/geometry/camera_model.hpp"

namespace reflex::vision {
using geometry::CameraKind;
using geometry::CameraModel;
using geometry::CameraPose;
using geometry::CameraSpec;
using geometry::GroundLut;
using geometry::GroundPoint;
using geometry::ImagePoint;
using geometry::Intrinsics;
using geometry::RadialMap;
using geometry::Vec3;
}  // namespace reflex::vision
