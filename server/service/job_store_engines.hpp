// The engines behind open_job_store() (job_store.hpp); only job_store.cpp
// and the engines' own files include this.
#pragma once

#include <memory>

#include "service/job_store.hpp"

namespace shearfoil::server {

std::unique_ptr<job_store> open_sqlite_store(store_options options);    // job_store_sqlite.cpp
std::unique_ptr<job_store> open_postgres_store(store_options options);  // job_store_postgres.cpp

}  // namespace shearfoil::server
