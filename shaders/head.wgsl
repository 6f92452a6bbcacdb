// Head shading: diffuse from a warm key and a cool fill, soft Blinn-Phong
// specular, a rim light from behind and a sky/ground ambient term. Colours
// are linear; the render target is sRGB, so the hardware encodes on write.

struct Globals {
    view_proj: mat4x4<f32>,
    camera_pos: vec4<f32>,
};

struct Model {
    model: mat4x4<f32>,
    // Rotation part for normals (the rig's transforms are rigid).
    normal: mat4x4<f32>,
};

@group(0) @binding(0) var<uniform> globals: Globals;
@group(1) @binding(0) var<uniform> model: Model;

struct VsIn {
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) color: vec4<f32>,
};

struct VsOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) color: vec3<f32>,
};

@vertex
fn vs_main(v: VsIn) -> VsOut {
    var out: VsOut;
    let world = model.model * vec4<f32>(v.position, 1.0);
    out.clip = globals.view_proj * world;
    out.world = world.xyz;
    out.normal = (model.normal * vec4<f32>(v.normal, 0.0)).xyz;
    out.color = v.color.rgb;
    return out;
}

// x^16 by repeated squaring: cheaper than pow() on a software rasteriser.
fn pow16(x: f32) -> f32 {
    let x2 = x * x;
    let x4 = x2 * x2;
    let x8 = x4 * x4;
    return x8 * x8;
}

// Lambert diffuse and a Blinn-Phong lobe (exponent 16, or 32 when sharp).
fn light(n: vec3<f32>, v: vec3<f32>, l: vec3<f32>, sharp: bool) -> vec2<f32> {
    let diffuse = max(dot(n, l), 0.0);
    let h = normalize(l + v);
    var spec = pow16(max(dot(n, h), 0.0));
    if (sharp) {
        spec = spec * spec;
    }
    return vec2<f32>(diffuse, select(0.0, spec, diffuse > 0.0));
}

@fragment
fn fs_main(in: VsOut) -> @location(0) vec4<f32> {
    var n = normalize(in.normal);
    let v = normalize(globals.camera_pos.xyz - in.world);
    // Back faces seen through openings (mouth, nostrils) shade as inside.
    if (dot(n, v) < -0.2) {
        n = -n;
    }
    let albedo = in.color;

    // Key: upper left of the viewer, warm. Fill: right, cool and weaker.
    let key_dir = normalize(vec3<f32>(-0.55, 0.55, 0.75));
    let fill_dir = normalize(vec3<f32>(0.75, 0.05, 0.55));
    let rim_dir = normalize(vec3<f32>(0.35, 0.45, -0.85));
    let key = light(n, v, key_dir, true);
    let fill = light(n, v, fill_dir, false);

    let sky = vec3<f32>(0.20, 0.21, 0.24);
    let ground = vec3<f32>(0.10, 0.08, 0.07);
    let ambient = mix(ground, sky, 0.5 + 0.5 * n.y);

    let key_color = vec3<f32>(1.00, 0.95, 0.88);
    let fill_color = vec3<f32>(0.38, 0.44, 0.55);
    var color = albedo * (ambient + key_color * key.x + fill_color * fill.x);
    color += vec3<f32>(0.16) * key.y + vec3<f32>(0.05) * fill.y;

    // Rim: light from behind grazing the silhouette.
    let facing = 1.0 - max(dot(n, v), 0.0);
    let rim = facing * facing * facing * max(dot(n, rim_dir) + 0.35, 0.0);
    color += vec3<f32>(0.55, 0.60, 0.70) * rim * 0.5;

    return vec4<f32>(min(color, vec3<f32>(1.0)), 1.0);
}
