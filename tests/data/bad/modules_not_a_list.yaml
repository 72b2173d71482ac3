name: modules-scalar
modules: m1
