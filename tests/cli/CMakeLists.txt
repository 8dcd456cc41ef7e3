# Tests of cli/ (emalive_add_test calls).
