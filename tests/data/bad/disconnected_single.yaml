name: disconnected-no-connections
modules: [m1, m2]
