/* A team's command items, in the C-compatible style of CAMBADA's HWcomm_rtdb.h. */
#ifndef TEST_CMD_H
#define TEST_CMD_H
struct CMD_Vel {
  float vx, vy, va;
  bool smallAdjustment;
};
struct CMD_Kicker {
  unsigned char power, engLvlHigh, engLvlLow;
};
#endif
