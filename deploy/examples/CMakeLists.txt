# Examples for outside clients of a running swarm (docs/topics.md), built with the project and
# run by integration.topics_doc.
add_executable(shoal-monitor-example monitor_subscriber.c)
target_link_libraries(shoal-monitor-example PRIVATE shoal_idl CycloneDDS::ddsc)
