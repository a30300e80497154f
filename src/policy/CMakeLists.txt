# msgpack-cxx's Debian config is named "msgpack" (target msgpackc-cxx); Beast and Asio are
# header-only parts of Boost. Both stay PRIVATE: no public header names their types.
find_package(msgpack 4 CONFIG REQUIRED)
find_package(Boost 1.74 REQUIRED)
find_package(Threads REQUIRED)

axisbench_layer(policy
  SOURCES value.cpp codec.cpp policy.cpp client.cpp remote_policy.cpp local_server.cpp bench.cpp
  PUBLIC_DEPS axisbench_core
  PRIVATE_DEPS msgpackc-cxx Boost::boost Threads::Threads)
# msgpack without its optional Boost adaptors (fewer headers to compile); Asio without its
# deprecated interfaces.
target_compile_definitions(axisbench_policy PRIVATE MSGPACK_NO_BOOST BOOST_ASIO_NO_DEPRECATED)
