# Tests of core/ (emalive_add_test calls).
