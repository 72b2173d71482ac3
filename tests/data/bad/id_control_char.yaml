# A module id with a control character (U+0001, written as a YAML escape).
modules: [m1, "m\x01"]
