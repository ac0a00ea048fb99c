# perf/
# Accuracy and cost of the REV tangents along a biaxial path (docs/tangents.md).
add_executable(tangent_study tangent_study.cpp)
target_link_libraries(tangent_study PRIVATE femxdem::batch femxdem_warnings)
