pkg_check_modules(epoxy REQUIRED IMPORTED_TARGET epoxy)
pkg_check_modules(egl REQUIRED IMPORTED_TARGET egl)

axisbench_layer(render
  SOURCES egl_context.cpp mesh.cpp renderer.cpp bench.cpp
  PUBLIC_DEPS axisbench_core
  PRIVATE_DEPS PkgConfig::epoxy PkgConfig::egl ${CMAKE_DL_LIBS})
