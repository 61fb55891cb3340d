# A small RAII layer over SQLite (sqlite.h), shared by the experiment's database and the batch
# mode's state database: its own target, as http is, so that neither depends on the other.
find_package(PkgConfig REQUIRED)
pkg_check_modules(AVP_SQLITE3 REQUIRED IMPORTED_TARGET sqlite3)

avp_library(sql SOURCES sqlite.cpp DEPS avpuppet::core PRIVATE_DEPS PkgConfig::AVP_SQLITE3)
