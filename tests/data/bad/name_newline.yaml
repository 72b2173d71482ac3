# An assembly name with a line break inside.
name: "two\nlines"
modules: [m1]
