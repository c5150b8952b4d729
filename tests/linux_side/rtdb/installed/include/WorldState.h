// A team's shared item, C++ like CAMBADA's Robot: a class with a constructor, bools, arrays and
// another header's class, in a namespace. Its size is known only to the compiler.
#ifndef TEST_WORLDSTATE_H
#define TEST_WORLDSTATE_H
#include "Vec.h"
namespace team {
class Robot {
 public:
  Robot() : number(0), running(false), coaching(false), orientation(0) {
    for (int i = 0; i < 3; ++i) battery[i] = 0;
  }
  int number;
  bool running;
  bool coaching;
  float battery[3];
  float orientation;
  geom::Vec pos, vel;
  geom::Vec debug[4];
};
}  // namespace team
#endif
