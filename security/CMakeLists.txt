# ptsurg::security — the DDS-Security keystore (libcrypto; no DDS): `ptsurg security
# init|check`, and the credentials every participant loads (docs/security.md).
find_package(OpenSSL 3 REQUIRED COMPONENTS Crypto)
add_library(ptsurg_security STATIC keystore.cpp)
add_library(ptsurg::security ALIAS ptsurg_security)
target_include_directories(ptsurg_security PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ptsurg_security PUBLIC OpenSSL::Crypto PRIVATE fmt::fmt ptsurg_warnings)
