name: connection-scalar
modules: [m1, m2]
connections:
  - m2 onto m1
