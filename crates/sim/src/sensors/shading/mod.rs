//! Surface appearance for the camera: materials and textures in linear
//! light, lights, and the sRGB transfer function.
//!
//! All shading is done in linear light: the world's sRGB colours are decoded
//! (IEC 61966-2-1) to linear reflectances and light colours, multiplied and
//! summed there, and the result is encoded back to sRGB 8-bit only at the end,
//! rounding to the nearest code.
//!
//! | part | module |
//! |---|---|
//! | the sRGB transfer function and its fast encoder | [`srgb`] |
//! | materials and textures (reflectance at a surface point) | [`texture`] |
//! | the ambient term, point lights and the irradiance kernels | [`lighting`] |
//! | daylight through windows: the sun by the hour, each window's light and glass | [`daylight`] |
//! | each room's interreflected light from its lamps and windows | [`indirect`] |

pub mod daylight;
pub mod indirect;
pub mod lighting;
pub mod srgb;
pub mod texture;

pub use lighting::{Lighting, PlaneTerm, PointLight, ROW_BLOCK, WallTerm, WindowPatch};
pub use srgb::{SrgbEncoder, linear, linear_to_srgb, srgb_to_linear};
pub use texture::{Appearance, Pattern, mix64, value_noise};
