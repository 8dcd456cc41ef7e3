# Tests of protocol/ (emalive_add_test calls).
