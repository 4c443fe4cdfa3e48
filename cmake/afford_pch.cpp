// The target whose precompiled header (cmake/afford_pch.hpp) every other target reuses.
