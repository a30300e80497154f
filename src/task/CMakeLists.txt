axisbench_layer(task
  SOURCES task_spec.cpp placement.cpp success.cpp expert.cpp predicate.cpp
    predicates/contact.cpp predicates/lift.cpp predicates/place.cpp predicates/joint.cpp
    predicates/upright.cpp predicates/inside.cpp predicates/cover.cpp predicates/all.cpp
    predicates/tcp_near.cpp predicates/grasped.cpp predicates/over.cpp predicates/released.cpp
    stages.cpp
  PUBLIC_DEPS axisbench_core axisbench_sim axisbench_cue)
