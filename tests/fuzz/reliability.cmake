# Fuzz targets added by the reliability work (issue 8): the remaining parsers of outside input.
# The TAPADM calibration ini (protocol/calibration), read by `solve --config` and serve.
emalive_add_fuzzer(fuzz_tapad_ini fuzz_tapad_ini.cpp LIBS emalive_protocol)
# The hub's HTTP request-target handling (server/hub/http_util): percent-decoding, query
# parameters and the static-file resolver that must never leave its root.
emalive_add_fuzzer(fuzz_http_path fuzz_http_path.cpp LIBS emalive_hub)
# Source URIs (drivers/source_uri): from the command line and the daemon configuration.
emalive_add_fuzzer(fuzz_source_uri fuzz_source_uri.cpp LIBS emalive_drivers)
