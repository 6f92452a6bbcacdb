// Head shading: diffuse from a key and a fill (wrapped further in red than
// in blue, for skin's soft, warm terminator), a rim light from behind and
// a sky/ground ambient term (per vertex), soft Blinn-Phong specular (per
// pixel). The lights come from the light preset in the globals.
// Colours are linear. On an sRGB render target the hardware encodes them on
// write; on a plain 8-bit target (ENCODE_SRGB, chosen by the renderer where
// nothing is blended or multisampled) the shader encodes them itself.

struct Globals {
    view_proj: mat4x4<f32>,
    camera_pos: vec4<f32>,
    // The light rig (a preset, turned with the camera): directions toward
    // each light (xyz; w unused) and linear colours times intensity (rgb;
    // the key's w is the strength of its specular highlight).
    key_dir: vec4<f32>,
    key_color: vec4<f32>,
    fill_dir: vec4<f32>,
    fill_color: vec4<f32>,
    rim_dir: vec4<f32>,
    rim_color: vec4<f32>,
    // Ambient light from above and from below.
    sky: vec4<f32>,
    ground: vec4<f32>,
    // Half vector of the eyes' catch light: a small light just up and to
    // the left of the camera.
    catch_dir: vec4<f32>,
};

struct Model {
    model: mat4x4<f32>,
    // Rotation part for normals (the rig's transforms are rigid).
    normal: mat4x4<f32>,
    // x: alpha mode (0 opaque, 1 mask, 2 blend), y: mask cutoff, z: 1 for
    // eyes (a sharp, bright key highlight: the catch light).
    material: vec4<f32>,
};

// The shader, not the target, encodes sRGB (a pipeline constant).
override ENCODE_SRGB: bool = false;

@group(0) @binding(0) var<uniform> globals: Globals;
@group(1) @binding(0) var<uniform> model: Model;
// The part's base-colour texture (1x1 white for parts without one, which
// are drawn by the untextured entry points and never sample it); it
// multiplies the vertex colour's lighting per pixel.
@group(1) @binding(1) var albedo: texture_2d<f32>;
@group(1) @binding(2) var albedo_sampler: sampler;

struct VsIn {
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) color: vec4<f32>,
};

struct VsInTextured {
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) color: vec4<f32>,
    @location(3) uv: vec2<f32>,
};

struct VsOut {
    @builtin(position) clip: vec4<f32>,
    // Diffuse, ambient and rim light, per vertex (the mesh is dense: a few
    // pixels per triangle at 512x512).
    @location(0) lit: vec3<f32>,
    // Per-pixel specular: the normal and the two half vectors.
    @location(1) normal: vec3<f32>,
    @location(2) half_key: vec3<f32>,
    @location(3) half_fill: vec3<f32>,
};

struct VsOutTextured {
    @builtin(position) clip: vec4<f32>,
    @location(0) lit: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) half_key: vec3<f32>,
    @location(3) half_fill: vec3<f32>,
    @location(4) uv: vec2<f32>,
    @location(5) alpha: f32,
};

// How far each channel's key light wraps past the terminator: light
// scattered under the skin comes out red, so red reaches furthest into
// the shade (a cheap stand-in for subsurface scattering).
const SKIN_WRAP: vec3<f32> = vec3<f32>(0.50, 0.30, 0.22);
const EYE_WRAP: vec3<f32> = vec3<f32>(0.1, 0.1, 0.1);

@vertex
fn vs_main(v: VsIn) -> VsOut {
    return shade_vertex(v.position, v.normal, v.color);
}

@vertex
fn vs_textured(v: VsInTextured) -> VsOutTextured {
    let s = shade_vertex(v.position, v.normal, v.color);
    return VsOutTextured(s.clip, s.lit, s.normal, s.half_key, s.half_fill, v.uv, v.color.a);
}

fn shade_vertex(position: vec3<f32>, normal: vec3<f32>, color: vec4<f32>) -> VsOut {
    var out: VsOut;
    let world = model.model * vec4<f32>(position, 1.0);
    out.clip = globals.view_proj * world;
    var n = normalize((model.normal * vec4<f32>(normal, 0.0)).xyz);
    let view = normalize(globals.camera_pos.xyz - world.xyz);
    // Back faces seen through openings (mouth, nostrils) shade as inside.
    if (dot(n, view) < -0.2) {
        n = -n;
    }
    let key_dir = globals.key_dir.xyz;
    let fill_dir = globals.fill_dir.xyz;
    // Wrapped key and fill, red wrapping furthest: the terminator softened
    // and warmed as skin scatters the light (eyes, hard and wet, barely).
    let wrap = select(SKIN_WRAP, EYE_WRAP, model.material.z > 0.0);
    let key = max((vec3<f32>(dot(n, key_dir)) + wrap) / (1.0 + wrap), vec3<f32>(0.0));
    let fill = max((vec3<f32>(dot(n, fill_dir)) + 0.5 * wrap) / (1.0 + 0.5 * wrap), vec3<f32>(0.0));
    let ambient = mix(globals.ground.rgb, globals.sky.rgb, 0.5 + 0.5 * n.y);
    var lit = color.rgb * (ambient + globals.key_color.rgb * key + globals.fill_color.rgb * fill);
    // Rim: light from behind grazing the silhouette.
    let facing = 1.0 - max(dot(n, view), 0.0);
    let rim = facing * facing * facing * max(dot(n, globals.rim_dir.xyz) + 0.35, 0.0);
    lit += globals.rim_color.rgb * rim * 0.5;
    out.lit = lit;
    out.normal = n;
    // Half vectors, zeroed where the light is behind the surface, scaled
    // by the highlight's strength.
    out.half_key = normalize(key_dir + view) * select(0.0, 1.0, dot(n, key_dir) > 0.0);
    out.half_fill = normalize(fill_dir + view) * select(0.0, 1.0, dot(n, fill_dir) > 0.0);
    return out;
}

// x^16 by repeated squaring: cheaper than pow() on a software rasteriser.
fn pow16(x: f32) -> f32 {
    let x2 = x * x;
    let x4 = x2 * x2;
    let x8 = x4 * x4;
    return x8 * x8;
}

@fragment
fn fs_main(in: VsOut) -> @location(0) vec4<f32> {
    return shade_pixel(in.lit, in.normal, in.half_key, in.half_fill);
}

// Textured parts, and parts whose alpha matters (masked or blended).
@fragment
fn fs_textured(in: VsOutTextured) -> @location(0) vec4<f32> {
    let base = textureSample(albedo, albedo_sampler, in.uv);
    let alpha = in.alpha * base.a;
    if (model.material.x == 1.0 && alpha < model.material.y) {
        discard;
    }
    let shaded = shade_pixel(in.lit * base.rgb, in.normal, in.half_key, in.half_fill);
    return vec4<f32>(shaded.rgb, select(1.0, alpha, model.material.x == 2.0));
}

// Linear to sRGB within 0.03 of a code (an off-by-one code in under 2 % of
// values): a fit in the square and fourth roots, far cheaper on a software
// rasteriser than the exact power curve.
fn encode_srgb(c: vec3<f32>) -> vec3<f32> {
    let s1 = sqrt(c);
    let s2 = sqrt(s1);
    let curve = 0.91274829 * s1 + 0.25446496 * s2 - 0.13226604 * c + 0.03565983 * c * s1 - 0.07050633;
    return select(curve, 12.92 * c, c <= vec3<f32>(0.0031308));
}

fn shade_pixel(lit: vec3<f32>, normal: vec3<f32>, half_key: vec3<f32>, half_fill: vec3<f32>) -> vec4<f32> {
    let n = normalize(normal);
    // The interpolated half vectors are not renormalised: they stay within
    // a fraction of a percent of unit length across a small triangle.
    let key = pow16(max(dot(n, half_key), 0.0));
    let fill = pow16(max(dot(n, half_fill), 0.0));
    // Skin's sheen: a broad, faint lobe under a tighter one, in the key's
    // colour (the broad one keeps the forehead from reading as plastic).
    let key2 = key * key;
    let sheen = globals.key_color.a * (0.35 * key + 0.65 * key2);
    // The catch light: on eyes, a sharp highlight where the surface faces
    // a small light just up and left of the camera (the branch is uniform
    // over a draw).
    var catch_light = 0.0;
    if (model.material.z > 0.0) {
        catch_light = 1.2 * pow16(pow16(max(dot(n, globals.catch_dir.xyz), 0.0)));
    }
    let color = min(
        lit + globals.key_color.rgb * sheen + vec3<f32>(catch_light) + globals.fill_color.rgb * (0.1 * fill),
        vec3<f32>(1.0),
    );
    if (ENCODE_SRGB) {
        return vec4<f32>(encode_srgb(color), 1.0);
    }
    return vec4<f32>(color, 1.0);
}
