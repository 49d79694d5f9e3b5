// The one instantiation of the dynamic agent, which dynamic_modules.hpp declares for every
// other translation unit.
#include "analyzer/dynamic/dynamic_modules.hpp"

template class rewardc::ModularAgent<rewardc::analyzer::DynamicModules>;
