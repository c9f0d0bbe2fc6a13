// A cell's geometry in a module for affine cells, through CellData's maps. Its twin for curved
// cells, geometry_curved.wgsl, defines the same names through the cell's map x(ξ); a module
// holds one of the two (ihos_family::wgsl::pieces).

// Whether the module draws curved cells (phase 1 then keys their samples for thinning).
const CURVED_GEOMETRY: bool = false;

// What a pipeline of this geometry adds to phase2.wgsl's PIPELINE_CODE: nothing.
const GEOMETRY_CODE: u32 = 0u;

// The geometry at a local point: its world point, the local → world map's linear part there
// (the rows of the tangent map, as CellData's to_world: what sizes a quad) and the world →
// local one (what turns a local gradient into a world one).
struct CellFrame {
    world: vec3<f32>,
    tangent: array<vec4<f32>, 3>,
    inverse: array<vec4<f32>, 3>,
}

fn cell_frame(cell: CellData, p: vec3<f32>) -> CellFrame {
    return CellFrame(affine_apply(cell.to_world, p), cell.to_world, cell.to_local);
}

// Phase 2's refinement of the view ray origin + t·dir in the cell, from the quad point at
// t_quad: Newton along the ray in local coordinates (phase2.wgsl's refine_along),
// parametrised from the quad point so that no large local coordinate cancels.
fn ray_hit(cell: CellData, iso: f32, origin: vec3<f32>, dir: vec3<f32>, t_quad: f32) -> RayHit {
    let p0 = affine_apply(cell.to_local, origin + t_quad * dir);
    let d = affine_linear(cell.to_local, dir);
    let r = refine_along(cell.base, cell.noise, p0, d, iso);
    return RayHit(t_quad + r.s, p0 + r.s * d, world_gradient(cell.to_local, r.grad), r.ok, r.left);
}
