# Fuzz target of the RTC3D codec (protocol/device). Corpus: corpus/fuzz_rtc3d_stream/.
emalive_add_fuzzer(fuzz_rtc3d_stream fuzz_rtc3d_stream.cpp LIBS emalive_protocol)
