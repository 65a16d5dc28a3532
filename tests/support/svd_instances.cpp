// The one translation unit that compiles the SVDs svd_instances.hpp declares.
#include "svd_instances.hpp"

IBVS_TEST_LAW_SVDS(template)
