# emalive_add_bench(...) calls, one per benchmark
