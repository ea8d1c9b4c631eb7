//! The hand in and out of files: URDF read and written, the side file for
//! what URDF cannot say, STL collision meshes, meshes of the collision
//! shapes for exported visuals, and the links' mass properties for the
//! URDF `<inertial>` elements.

pub mod inertia;
pub mod mesh;
pub mod side;
pub mod stl;
pub mod urdf_in;
pub mod urdf_out;
