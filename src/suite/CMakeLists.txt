find_package(OpenSSL REQUIRED COMPONENTS Crypto)  # sha256 of suite files
axisbench_layer(suite
  SOURCES fingerprint.cpp hash.cpp manifest.cpp run.cpp spec.cpp
  PUBLIC_DEPS axisbench_core axisbench_cue axisbench_render axisbench_rollout
  PRIVATE_DEPS axisbench_sim axisbench_task axisbench_score OpenSSL::Crypto)
