// HEROIC scene shader: one pass writes three targets per camera.
//   location 0: lit colour (Rgba8UnormSrgb), for people and the console
//   location 1: linear depth in metres along the optical axis (R32Float), 0 = no return
//   location 2: instance id (R32Uint): the entity id, 0 = sky, 0xFFFFFFFF = terrain
// Instances live in a storage buffer uploaded once per scene; each frame uploads only the
// camera and the list of instances that survived frustum culling.

struct Camera {
    // clip_from_world (reverse-Z, infinite far plane)
    clip_from_world: mat4x4<f32>,
    // camera_from_world, camera frame x right, y down, z forward (metres)
    camera_from_world: mat4x4<f32>,
    eye_world: vec4<f32>,
    sun_dir_world: vec4<f32>,
};

struct Instance {
    world_from_local: mat4x4<f32>,
    normal_x: vec4<f32>,
    normal_y: vec4<f32>,
    normal_z: vec4<f32>,
    colour: vec4<f32>,
    id: vec4<u32>,
};

@group(0) @binding(0) var<uniform> camera: Camera;
@group(0) @binding(1) var<storage, read> instances: array<Instance>;
@group(0) @binding(2) var<storage, read> visible: array<u32>;

struct VertexIn {
    @location(0) position_local: vec3<f32>,
    @location(1) normal_local: vec3<f32>,
};

struct VertexOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) normal_world: vec3<f32>,
    @location(1) depth_m: f32,
    @location(2) colour: vec3<f32>,
    @location(3) @interpolate(flat) id: u32,
    @location(4) position_world: vec3<f32>,
};

@vertex
fn vs_main(v: VertexIn, @builtin(instance_index) slot: u32) -> VertexOut {
    let inst = instances[visible[slot]];
    let world = inst.world_from_local * vec4<f32>(v.position_local, 1.0);
    let normal_from_local = mat3x3<f32>(inst.normal_x.xyz, inst.normal_y.xyz, inst.normal_z.xyz);
    var out: VertexOut;
    out.clip = camera.clip_from_world * world;
    out.normal_world = normal_from_local * v.normal_local;
    out.depth_m = (camera.camera_from_world * world).z;
    out.colour = inst.colour.rgb;
    out.id = inst.id.x;
    out.position_world = world.xyz;
    return out;
}

struct FragmentOut {
    @location(0) colour: vec4<f32>,
    @location(1) depth_m: f32,
    @location(2) id: u32,
};

@fragment
fn fs_main(in: VertexOut, @builtin(front_facing) front: bool) -> FragmentOut {
    var n = normalize(in.normal_world);
    if (!front) {
        n = -n;
    }
    let sun = max(dot(n, camera.sun_dir_world.xyz), 0.0);
    let sky = 0.5 + 0.5 * n.z;
    let light = 0.22 + 0.18 * sky + 0.7 * sun;
    // Distance haze, so that far things read as far.
    let dist = length(in.position_world - camera.eye_world.xyz);
    let haze = clamp(dist / 600.0, 0.0, 0.45);
    let lit = mix(in.colour * light, vec3<f32>(0.62, 0.72, 0.84), haze);
    var out: FragmentOut;
    out.colour = vec4<f32>(lit, 1.0);
    out.depth_m = in.depth_m;
    out.id = in.id;
    return out;
}
