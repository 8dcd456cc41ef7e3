# emalive_hub: HTTP + WebSocket streaming on one port. hub.cpp is the only server translation
# unit that includes WebSocket++ (0.8.2, standalone Asio, C++17); keep it that way (compile time).
find_package(websocketpp REQUIRED)
add_library(emalive_hub STATIC
  hub.cpp
  hub_options.cpp
  http_util.cpp
  auth_backoff.cpp
  latency_stats.cpp
  prometheus_text.cpp
)
target_include_directories(emalive_hub PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(emalive_hub PUBLIC emalive_protocol nlohmann_json::nlohmann_json emalive_drivers emalive_log
                                  PRIVATE websocketpp::websocketpp emalive_asio)
