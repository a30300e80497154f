axisbench_test(render_test
  SOURCES egl_context_test.cpp mesh_test.cpp renderer_test.cpp bench_test.cpp
  LIBS axisbench_render)
