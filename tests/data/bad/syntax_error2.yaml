name: bad-indentation
modules: [m1, m2]
connections:
  - active: m2
    passive: m1
     face: C2
