//! glTF 2.0 binary export with TEXCOORD_1 and MOZ_lightmap.
