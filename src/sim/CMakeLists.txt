axisbench_layer(sim
  SOURCES urdf.cpp kinematics.cpp world.cpp robot.cpp objects.cpp bench_physics.cpp
  PUBLIC_DEPS axisbench_core
  PRIVATE_DEPS axisbench_bullet PkgConfig::urdfdom)
