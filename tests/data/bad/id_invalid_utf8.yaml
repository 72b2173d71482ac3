# A module id that is not UTF-8 (the byte 0xFF).
modules: [m1,
  mÿ2]
