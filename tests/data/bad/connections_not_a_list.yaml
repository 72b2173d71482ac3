name: connections-scalar
modules: [m1, m2]
connections: m2-m1
