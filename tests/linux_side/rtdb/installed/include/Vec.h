// A team's geometry type, C++ (a class in a namespace), as CAMBADA's item structs use.
#ifndef TEST_VEC_H
#define TEST_VEC_H
namespace geom {
class Vec {
 public:
  Vec() : x(0), y(0) {}
  Vec(double a, double b) : x(a), y(b) {}
  double x, y;
};
}  // namespace geom
#endif
