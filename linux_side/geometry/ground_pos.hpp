// A ground position relative to the robot (x forward, y left, metres) in float: the form trackers
// store in their fixed-size results (trivially copyable, may live in shared memory).
#pragma once

namespace reflex::geometry {

struct GroundPos {
  float x = 0, y = 0;
};

}  // namespace reflex::geometry
