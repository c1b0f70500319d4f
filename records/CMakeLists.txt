# ffrig_records: the JSON files the processes and the launcher agree on, one type each with its
# one writer and one reader (index.json: index.hpp; session.json: session.hpp; a task end in
# controller.json and session.json: task_end_json.hpp). Their schemas are schemas/*.schema.json (the Python side
# validates against them). A library of its own, below the bus: it needs the message types and
# nlohmann-json only, so a test or a tool reads a session's files without linking LCM's glue.
add_library(ffrig_records STATIC src/index.cpp src/session.cpp src/task_end_json.cpp)
target_include_directories(ffrig_records PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(ffrig_records PUBLIC ffrig_lcmtypes nlohmann_json::nlohmann_json
                      PRIVATE fmt::fmt ffrig_warnings)
