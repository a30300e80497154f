axisbench_layer(sim
  SOURCES urdf.cpp kinematics.cpp world.cpp objects.cpp motion.cpp bench_physics.cpp engine.cpp
  PUBLIC_DEPS axisbench_core
  PRIVATE_DEPS axisbench_bullet PkgConfig::urdfdom)
