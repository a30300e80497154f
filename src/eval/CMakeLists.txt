axisbench_layer(eval
  SOURCES bench_closed_loop.cpp bench_render.cpp demo.cpp episode.cpp evaluate.cpp observer.cpp
          provenance.cpp records.cpp render_views.cpp report.cpp report_page.cpp scorecard.cpp
          scorecard_page.cpp suite.cpp sweep.cpp workers.cpp
  PUBLIC_DEPS axisbench_core axisbench_sim axisbench_render axisbench_cue axisbench_task
              axisbench_policy axisbench_io)
find_package(OpenSSL REQUIRED COMPONENTS Crypto)  # sha256 of suite files (suite.cpp)
target_link_libraries(axisbench_eval PRIVATE OpenSSL::Crypto)
