# Fuzz targets of the format readers (protocol/formats), one per reader.
foreach(reader ag500_amp ag50x_amp ag500_pos ag50x_pos carstens_txt est_track bvh auto_detect sweep_random)
  emalive_add_fuzzer(fuzz_${reader} fuzz_${reader}.cpp LIBS emalive_protocol)
  target_include_directories(fuzz_${reader} PRIVATE ${PROJECT_SOURCE_DIR})
endforeach()
