// Anchor for the shared precompiled header (src/pch.hpp).
