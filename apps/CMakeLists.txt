# The programs a robot runs.
add_subdirectory(ibvs_servo)
