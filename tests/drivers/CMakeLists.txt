# Tests of drivers/ (emalive_add_test calls).
