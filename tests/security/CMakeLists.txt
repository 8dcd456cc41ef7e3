# Security rules of every network input (docs/security.md): the hub's guards as functions, and
# security_serve.py trying each rule with real sockets against a live `emalive serve`. Rows for
# docs/reliability.md go to $EMALIVE_RELIABILITY_DIR/security.tsv when that is set.
emalive_add_test(security_http_util_test SOURCES http_util_test.cpp LIBS emalive_hub LABELS security)
if(EXISTS /usr/bin/python3)
  foreach(group http ws tokens)
    add_test(NAME security.${group}
             COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/security_serve.py $<TARGET_FILE:emalive> ${group})
    set_tests_properties(security.${group} PROPERTIES TIMEOUT 90 SKIP_RETURN_CODE 77 LABELS security)
  endforeach()
endif()
