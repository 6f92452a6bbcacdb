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
    // The head pose's rotation (rest to world): directions fixed in the
    // head (hair flow, the lids' shadow on the eyes) turn with it.
    head_rot: mat4x4<f32>,
    // x: 1 with hair, 0 bald (`--hair none`); y: shell layers drawn (hair
    // and brows alike); z: unused; w: strands to a clump (1: single
    // strands).
    look: vec4<f32>,
};

struct Model {
    model: mat4x4<f32>,
    // Rotation part for normals (the rig's transforms are rigid).
    normal: mat4x4<f32>,
    // x: alpha mode (0 opaque, 1 mask, 2 blend), y: mask cutoff, z: 1 for
    // eyes, w: 1 for the mouth and teeth (what PART_EYE and PART_MOUTH
    // compile in: the shader reads x and y only).
    material: vec4<f32>,
    // Eyes: the centre of the ball in world space.
    centre: vec4<f32>,
};

// The shader, not the target, encodes sRGB (a pipeline constant).
override ENCODE_SRGB: bool = false;
// The part is an eye (the lids' shadow, the catch light) or the mouth or
// teeth (a highlight that dims in their shade): pipeline constants, as
// lavapipe runs both sides of a branch on the material (see the detail's
// constants below), and every other part would pay for them. They match
// the material's z and w.
override PART_EYE: bool = false;
override PART_MOUTH: bool = false;

@group(0) @binding(0) var<uniform> globals: Globals;
// A storage buffer, not a uniform one (see src/render/setup.rs: lavapipe
// would recompile the pipelines whenever it changes).
@group(1) @binding(0) var<storage, read> model: Model;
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
    let wrap = select(SKIN_WRAP, EYE_WRAP, PART_EYE);
    var key = max((vec3<f32>(dot(n, key_dir)) + wrap) / (1.0 + wrap), vec3<f32>(0.0));
    // Inside the mouth the key reaches only what sees it between the lips:
    // the share the renderer works out each frame, in the colour's alpha
    // (src/render/lips.rs).
    var through = 1.0;
    if (PART_MOUTH) {
        through = color.a;
        key *= through;
    }
    let fill = max((vec3<f32>(dot(n, fill_dir)) + 0.5 * wrap) / (1.0 + 0.5 * wrap), vec3<f32>(0.0));
    let ambient = mix(globals.ground.rgb, globals.sky.rgb, 0.5 + 0.5 * n.y);
    var lit = color.rgb * (ambient + globals.key_color.rgb * key + globals.fill_color.rgb * fill);
    // Rim: light from behind grazing the silhouette.
    let facing = 1.0 - max(dot(n, view), 0.0);
    var rim = facing * facing * facing * max(dot(n, globals.rim_dir.xyz) + 0.35, 0.0);
    // Inside the mouth the rim light reaches only what the light baked
    // into the colours reaches: the surfaces seen edge-on through the
    // lips (the tongue's sides, the back teeth) would glow blue-grey in
    // the dark otherwise.
    if (PART_MOUTH) {
        rim *= mouth_light(color.rgb);
    }
    lit += globals.rim_color.rgb * rim * 0.5;
    // Eyes: the upper lid and the brow ridge shade the top of the ball
    // (fixed in the head as the eye turns), the socket its sides.
    if (PART_EYE) {
        let up = (globals.head_rot * vec4<f32>(0.0, 1.0, 0.0, 0.0)).xyz;
        let from_centre = normalize(world.xyz - model.centre.xyz);
        let lid = smoothstep(0.2, 0.62, dot(from_centre, up));
        let side = 1.0 - max(dot(from_centre, (globals.head_rot * vec4<f32>(0.0, 0.0, 1.0, 0.0)).xyz), 0.0);
        lit *= (1.0 - 0.55 * lid) * (1.0 - 0.35 * side * side);
    }
    out.lit = lit;
    out.normal = n;
    // Half vectors, zeroed where the light is behind the surface, scaled
    // by the highlight's strength.
    out.half_key = normalize(key_dir + view) * select(0.0, through, dot(n, key_dir) > 0.0);
    out.half_fill = normalize(fill_dir + view) * select(0.0, 1.0, dot(n, fill_dir) > 0.0);
    return out;
}

// Inside the mouth, how much of the light reaches a surface whose colour
// (or lit colour) is `c`: its luminance, which holds the occlusion baked
// in, full from 0.4 up. It scales the rim light and the highlight there.
fn mouth_light(c: vec3<f32>) -> f32 {
    return min(dot(c, vec3<f32>(0.2126, 0.7152, 0.0722)) * 2.5, 1.0);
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
    var sheen = globals.key_color.a * (0.35 * key + 0.65 * key2);
    // The mouth and teeth (PART_MOUTH): the highlight dims with the light
    // their colours hold (the occlusion baked in, which follows the lips'
    // gap), so teeth deep in the mouth do not glint in its dark.
    if (PART_MOUTH) {
        sheen *= mouth_light(lit);
    }
    // The catch light: on eyes, a sharp highlight where the surface faces
    // a small light just up and left of the camera.
    var catch_light = 0.0;
    if (PART_EYE) {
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

// ---------------------------------------------------------------------
// The bundled head's detail (parts with look masks, `_LOOK` in the GLB):
// strand-textured hair with an anisotropic highlight and shells over it,
// brows as alpha-tested strands on shells, tapered alpha-tested lashes,
// pores and lip lines as a bump, gloss that varies over the face, the wet
// line of the lower lids. Rest positions (metres, rig space) carry every
// pattern, so nothing swims as the head turns or the face moves.

struct VsInDetail {
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) color: vec4<f32>,
    @location(4) rest: vec3<f32>,
    // r: hair share, g: brow share, b: gloss (0.25 rough cheeks to 0.75
    // the T-zone; above 0.8 the lips), a: wet line. Lashes: r is the
    // share of the lash's length from its root.
    @location(5) masks: vec4<f32>,
};

struct VsOutDetail {
    @builtin(position) clip: vec4<f32>,
    @location(0) lit: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) half_key: vec3<f32>,
    @location(3) half_fill: vec3<f32>,
    @location(4) rest: vec3<f32>,
    @location(5) masks: vec4<f32>,
    @location(6) world: vec3<f32>,
    // Shells: how far out this layer lies (0 the skin, 1 the outermost).
    @location(7) layer: f32,
    // The skin's highlight, per vertex from its masks: the weights of the
    // key's lobe and of its square (the gloss, the wet line, no sheen
    // under hair) and of the lips' tighter one.
    @location(8) sheen: vec3<f32>,
    // Strand coordinates, per vertex (the hair's xy, the brows' zw; see
    // hair_coords and brow_coords), and the hair's flow in the world.
    @location(9) strands: vec4<f32>,
    @location(10) flow: vec3<f32>,
};

// Linear albedo ratios of hair and brow to the skin beneath them (the
// colours `make-head` paints, srgb(52, 38, 30), srgb(66, 44, 30) and
// srgb(212, 160, 136)): the base colour keeps its baked occlusion.
const HAIR_OVER_SKIN: vec3<f32> = vec3<f32>(0.0522, 0.0551, 0.0527);
const BROW_OVER_SKIN: vec3<f32> = vec3<f32>(0.0827, 0.0716, 0.0527);
// Hair and brow shells: depth at full share (metres; short hair 4 mm,
// brow hairs lying nearly flat 1.2 mm).
const HAIR_DEPTH: f32 = 0.004;
const BROW_DEPTH: f32 = 0.0012;
// The hair flows from a crown whorl behind the top of the head: the
// centre of the skull and the axis toward the whorl (rig space, metres).
const HAIR_CENTRE: vec3<f32> = vec3<f32>(0.0, 0.05, 0.0);
const CROWN_AXIS: vec3<f32> = vec3<f32>(0.0, 0.894, -0.447);
// Strands around the whorl, and the length of a strand's segment along
// its flow (radians of arc from the whorl).
const HAIR_STRANDS: f32 = 1400.0;
const HAIR_SEGMENT: f32 = 0.12;
// Brow hairs: spacing across (metres) and length along them.
const BROW_SPACING: f32 = 0.00034;
const BROW_LENGTH: f32 = 0.004;
// Pores: cell size (metres) and pit depth (metres); lip lines' spacing.
const PORE_CELL: f32 = 0.00045;
const PORE_DEPTH: f32 = 0.00004;
const LIP_LINE_SPACING: f32 = 0.0011;
// Lashes: spacing along the lid (metres).
const LASH_SPACING: f32 = 0.0004;

// What a detail draw computes (pipeline constants). lavapipe runs both sides
// of every branch, uniform or not, under a mask, so work a draw does not need
// is compiled out instead of branched around: the renderer draws the skin's
// triangles in groups by what their corners carry (hair, brow, lips), and
// leaves the pores and lip lines out where a pixel covers more than a pore
// (where the bump below fades them out anyway).
override DETAIL_HAIR: bool = true;
override DETAIL_BROW: bool = true;
override DETAIL_LIPS: bool = true;
override DETAIL_PORES: bool = true;
// The hair's and brows' strands one by one, with shells over them, where a
// pixel is narrow enough to resolve them (the 1024² face framing). Where it
// is not (512², 1080p) strands finer than a pixel, sampled once per pixel,
// came out as noise that boiled from one frame to the next as the head
// moved: there they are drawn as clumps (`globals.look.w` strands to a
// clump, each over two pixels wide) and the skin's layer carries the
// shells' density too.
override DETAIL_STRANDS: bool = true;

// A hash of integer cell coordinates to [0, 1): deterministic on any
// device (integer arithmetic only).
fn hash3(c: vec3<f32>) -> f32 {
    let v = bitcast<vec3<u32>>(vec3<i32>(c));
    var h = (v.x * 0x8da6b343u) ^ (v.y * 0xd8163841u) ^ (v.z * 0xcb1ab31fu);
    h = (h ^ (h >> 16u)) * 0x7feb352du;
    h = (h ^ (h >> 15u)) * 0x846ca68bu;
    h = h ^ (h >> 16u);
    return f32(h >> 8u) * (1.0 / 16777216.0);
}

fn hash2(c: vec2<f32>) -> f32 {
    return hash3(vec3<f32>(c, 17.0));
}

// Smooth value noise in [0, 1) over cells of unit size (8 hashes).
fn value_noise(p: vec3<f32>) -> f32 {
    let c = floor(p);
    let f = p - c;
    let s = f * f * (3.0 - 2.0 * f);
    let x00 = mix(hash3(c), hash3(c + vec3<f32>(1.0, 0.0, 0.0)), s.x);
    let x10 = mix(hash3(c + vec3<f32>(0.0, 1.0, 0.0)), hash3(c + vec3<f32>(1.0, 1.0, 0.0)), s.x);
    let x01 = mix(hash3(c + vec3<f32>(0.0, 0.0, 1.0)), hash3(c + vec3<f32>(1.0, 0.0, 1.0)), s.x);
    let x11 = mix(hash3(c + vec3<f32>(0.0, 1.0, 1.0)), hash3(c + vec3<f32>(1.0, 1.0, 1.0)), s.x);
    return mix(mix(x00, x10, s.y), mix(x01, x11, s.y), s.z);
}

// The mean coverage of `strand`'s pattern (over its cells' random tones,
// phases and lengths, and along the strands): what a pixel covering many
// strands averages it to.
fn strand_mean(thin: f32) -> f32 {
    // (1 - 0.9 thin) of the cells are alive; a segment of length a (0.55 to
    // 1 of the cycle, uniform) and width 1 - 0.4 seg covers a - 0.2 a²
    // of it on average, 0.6515.
    return 0.9 * max(1.0 - thin, 0.0) * max(1.0 - 0.9 * thin, 0.0) * 0.6515;
}

// One strand pattern: `across` counts strands, `along` runs with them.
// x: coverage (1 on a strand, 0 between), y: the strand's own tone (0..1).
// `thin` narrows the strands (0 full width, 1 gone) and shortens them; `w`
// is a pixel's width across them, in strands: the edges are smoothed over
// it, and as it nears a strand the pattern fades to its mean coverage and
// tone (so strands never sample below a pixel).
fn strand(across: f32, along: f32, thin: f32, w: f32) -> vec2<f32> {
    let mean = vec2<f32>(strand_mean(thin), 0.5);
    let cell = floor(across);
    let h = hash2(vec2<f32>(cell, 1.0));
    let h2 = hash2(vec2<f32>(cell, 2.0));
    // A segment of the strand, of random phase and length.
    let seg = fract(along + h2);
    let x = abs(fract(across) - 0.5) * 2.0;
    let width = 0.9 * (1.0 - thin) * (1.0 - 0.4 * seg);
    let alive = step(thin * 0.9, h) * step(seg, 0.55 + 0.45 * h2);
    // x runs 0..1 over half a strand: a pixel spans 2w of it.
    let edge = clamp((width - x) / max(2.0 * w, 1e-4) + 0.5, 0.0, 1.0);
    return mix(vec2<f32>(edge * alive, h), mean, smoothstep(0.6, 1.2, w));
}

// The hair's strand coordinates at a rest position: around the whorl
// and away from it.
fn hair_coords(rest: vec3<f32>) -> vec2<f32> {
    let d = normalize(rest - HAIR_CENTRE);
    let e1 = vec3<f32>(1.0, 0.0, 0.0);
    let e2 = cross(CROWN_AXIS, e1);
    // The branch cut of the angle lies at the nape, seldom seen.
    let around = atan2(dot(d, e1), -dot(d, e2));
    let c = clamp(dot(d, CROWN_AXIS), -1.0, 1.0);
    let polar = acos(c);
    // Fewer strands toward the whorl, where they would crowd below a
    // pixel and show as rings: they merge as they near it (sin(polar) as
    // the root, far cheaper than sin() on a software rasteriser).
    let strands = HAIR_STRANDS * clamp(sqrt(1.0 - c * c) * 2.5, 0.1, 1.0);
    return vec2<f32>(around * (strands / 6.2831853), polar / HAIR_SEGMENT);
}

// The hair's flow direction in the world at a rest position: away from
// the whorl.
fn hair_flow(rest: vec3<f32>) -> vec3<f32> {
    let d = normalize(rest - HAIR_CENTRE);
    let t_rest = dot(d, CROWN_AXIS) * d - CROWN_AXIS;
    return (globals.head_rot * vec4<f32>(t_rest, 0.0)).xyz;
}

// The flow `t` laid in the surface of normal `n`.
fn hair_tangent(t: vec3<f32>, n: vec3<f32>) -> vec3<f32> {
    return normalize(t - n * dot(n, t) + vec3<f32>(1e-6, 0.0, 0.0));
}

// Brow strand coordinates: hairs run outward from the nose, rising a
// little (one direction per brow: a direction that varied over the brow
// bent the strand cells into visible arcs).
fn brow_coords(rest: vec3<f32>) -> vec2<f32> {
    let side = select(-1.0, 1.0, rest.x >= 0.0);
    let t = normalize(vec2<f32>(side, 0.45));
    let q = rest.xy;
    return vec2<f32>(dot(q, vec2<f32>(-t.y, t.x)) / BROW_SPACING, dot(q, t) / BROW_LENGTH);
}

// Kajiya-Kay: highlights across the strand direction `t`; a white primary
// and a broader one shifted toward the tip, in the hair's colour.
fn hair_highlight(t: vec3<f32>, half_key: vec3<f32>, tone: f32, tint: vec3<f32>) -> vec3<f32> {
    let visible = min(dot(half_key, half_key) * 4.0, 1.0);
    let th = dot(t, half_key) + (tone - 0.5) * 0.25;
    let s1 = max(1.0 - th * th, 0.0);
    let th2 = th - 0.18;
    let s2 = max(1.0 - th2 * th2, 0.0);
    let primary = pow16(s1) * pow16(s1);
    let secondary = pow16(s2);
    return globals.key_color.rgb * visible * (0.06 * primary + 0.35 * secondary * tint);
}

// Height of the skin's fine relief (metres, negative into the skin):
// pores in cells of 0.45 mm, and on the lips fine vertical lines.
fn skin_relief(rest: vec3<f32>, lips: f32) -> f32 {
    let q = rest / PORE_CELL;
    let cell = floor(q);
    let h = hash3(cell);
    let jitter = vec3<f32>(hash3(cell + 31.0), hash3(cell + 57.0), hash3(cell + 83.0)) - 0.5;
    let r = length(fract(q) - 0.5 - 0.4 * jitter);
    let pit = step(h, 0.45) * (1.0 - smoothstep(0.08, 0.3, r));
    if (!DETAIL_LIPS) {
        return -PORE_DEPTH * pit;
    }
    // The lips' furrows run up and down, bent by a smooth noise (a regular
    // wave made them read as a woven fabric), each of its own depth and
    // broken along its length into pieces of 3 to 8 mm that taper out.
    let bend = value_noise(rest * vec3<f32>(260.0, 380.0, 260.0)) - 0.5;
    let u = rest.x / LIP_LINE_SPACING + 1.6 * bend;
    let k = floor(u);
    let t = rest.y / 0.004 * (0.5 + hash2(vec2<f32>(k, 7.0))) + hash2(vec2<f32>(k, 8.0));
    let piece = floor(t);
    let along = fract(t);
    let depth = hash2(vec2<f32>(k, piece));
    let across = abs(fract(u) - 0.5) * 2.0;
    let taper = smoothstep(0.0, 0.4, along) * (1.0 - smoothstep(0.6, 1.0, along));
    let furrow = (1.0 - smoothstep(0.0, 0.35 + 0.3 * depth, across)) * taper;
    return -PORE_DEPTH * (pit * (1.0 - lips) + lips * 1.1 * depth * depth * furrow);
}

fn shade_detail_vertex(v: VsInDetail, offset: f32, layer: f32) -> VsOutDetail {
    let position = v.position + normalize(v.normal) * offset;
    let s = shade_vertex(position, v.normal, v.color);
    let world = (model.model * vec4<f32>(position, 1.0)).xyz;
    // Skin gloss: the T-zone oilier (a brighter, tighter highlight), the
    // cheeks rougher (a dim, broad one); lips wettest; none under the hair.
    // The wet line: a thin, bright, moist strip along the lower lids.
    let gloss = v.masks.b;
    let wet = v.masks.a;
    let oily = smoothstep(0.25, 0.75, gloss);
    let strength = globals.key_color.a * mix(0.7, 1.35, oily) * (1.0 - v.masks.r * globals.look.x);
    let lips = smoothstep(0.8, 0.95, gloss);
    let sheen = vec3<f32>(
        strength * mix(0.5, 0.25, oily) + wet * 2.0,
        strength * mix(0.5, 0.75, oily),
        globals.key_color.a * lips * 0.8,
    );
    let lit = mix(s.lit, s.lit * 0.7 + globals.sky.rgb * 0.35 + vec3<f32>(0.06), wet);
    // The strands' coordinates vary smoothly over a triangle, so they are
    // interpolated rather than computed per pixel (the angles and the flow
    // once a vertex). Triangles across the hair's branch cut, at the nape,
    // span so many strands that they fade to the strands' mean.
    var strands = vec4<f32>(0.0);
    var flow = vec3<f32>(0.0);
    if (DETAIL_HAIR) {
        strands = vec4<f32>(hair_coords(v.rest), strands.zw);
        flow = hair_flow(v.rest);
    }
    if (DETAIL_BROW) {
        strands = vec4<f32>(strands.xy, brow_coords(v.rest));
    }
    return VsOutDetail(s.clip, lit, s.normal, s.half_key, s.half_fill, v.rest, v.masks, world, layer, sheen, strands, flow);
}

@vertex
fn vs_detail(v: VsInDetail) -> VsOutDetail {
    return shade_detail_vertex(v, 0.0, 0.0);
}

// Shells: the hair and brow triangles again, pushed out along the normal
// by a fraction of their depth per layer (where the strands are drawn).
@vertex
fn vs_shell(v: VsInDetail, @builtin(instance_index) layer: u32) -> VsOutDetail {
    let layers = globals.look.y;
    let f = f32(layer + 1u) / max(layers, 1.0);
    let depth = v.masks.r * HAIR_DEPTH * globals.look.x + v.masks.g * BROW_DEPTH;
    return shade_detail_vertex(v, depth * f, f);
}

// A pixel's width across the strands at a point whose strand coordinate
// is `across` (the coordinate's screen derivatives; in uniform control
// flow).
fn strands_per_pixel(across: f32) -> f32 {
    return abs(dpdx(across)) + abs(dpdy(across));
}

// A pixel's width across the hair's strands (x) and the brows' hairs (y),
// from the screen derivatives of their coordinates (so called in uniform
// control flow).
fn footprints(in: VsOutDetail) -> vec2<f32> {
    var w = vec2<f32>(1.0);
    if (DETAIL_HAIR) {
        w.x = strands_per_pixel(in.strands.x);
    }
    if (DETAIL_BROW) {
        w.y = strands_per_pixel(in.strands.z);
    }
    return w;
}

// Hair and brow on shell `layer` (0 the skin) at strand coordinates `hc`
// (hair) and `bc` (brows), a pixel `w.x` hair strands and `w.y` brow hairs
// wide: x coverage, y tone, z the share that is brow rather than hair.
// The strands are gathered into clumps of `globals.look.w`.
fn hair_at(in: VsOutDetail, hc: vec2<f32>, bc: vec2<f32>, w: vec2<f32>, layer: f32, thin: f32) -> vec3<f32> {
    let hair = in.masks.r * globals.look.x;
    let brow = in.masks.g;
    let clump = globals.look.w;
    var c = vec2<f32>(0.0, 0.5);
    var is_brow = 0.0;
    if (DETAIL_BROW && brow > hair) {
        c = strand((bc.x + layer * 0.5) / clump, bc.y, mix(1.0 - brow, 1.0, thin), w.y / clump);
        is_brow = 1.0;
    } else if (DETAIL_HAIR && hair > 0.0) {
        c = strand((hc.x + layer * 2.0) / clump, hc.y, mix(1.0 - hair, 1.0, thin), w.x / clump);
    }
    return vec3<f32>(c, is_brow);
}

// Clumps of strands as smooth bands: `across` counts clumps, `along` runs
// with them (a clump's strength and tone drift along it, smoothly from one
// unit of `along` to the next). x: density, 0..1 about a mean of 0.5, y:
// tone; both fade to their mean where a pixel (`w` clumps wide) nears a
// clump. Smooth, so they move with the head without snapping from pixel to
// pixel.
fn bands(across: f32, along: f32, w: f32) -> vec2<f32> {
    let cell = vec2<f32>(floor(across), floor(along));
    let next = cell + vec2<f32>(0.0, 1.0);
    let t = smoothstep(0.0, 1.0, fract(along));
    let h = mix(hash2(cell), hash2(next), t);
    let h2 = mix(hash2(cell + vec2<f32>(0.5, 0.0)), hash2(next + vec2<f32>(0.5, 0.0)), t);
    let profile = 0.5 - 0.5 * cos(6.2831853 * fract(across));
    // The tone is the clump's in its middle and the mean at its edges, so
    // that neighbouring clumps meet without a seam.
    let c = vec2<f32>(profile * (1.6 * h * h + 0.2), mix(0.5, h2, profile));
    return mix(c, vec2<f32>(0.5), smoothstep(0.25, 0.5, w));
}

// `bands` wide enough for the pixel: where a pixel spans more than a
// third of a clump (toward the whorl, where the strands crowd, and at
// grazing angles), clumps of two, four, ... clumps, blended between the
// two nearest as a mipmap blends its levels.
fn wide_bands(across: f32, along: f32, w: f32) -> vec2<f32> {
    let level = max(log2(max(3.0 * w, 1e-6)), 0.0);
    let s0 = exp2(floor(level));
    let a = bands(across / s0, along, w / s0);
    let b = bands(across / (2.0 * s0), along, w / (2.0 * s0));
    return mix(a, b, fract(level));
}

// Hair and brow where a pixel is too wide for single strands (no shells):
// the density of the skin's layer and the shells' together (their mean
// coverage, as if seen straight down through them), modulated by clumps
// of full-width strands so it reads as combed hair, not paint. w: the
// clumps' own density (`bands`' x, about 0.37 on average).
fn clumped_at(in: VsOutDetail, hc: vec2<f32>, bc: vec2<f32>, w: vec2<f32>) -> vec4<f32> {
    let hair = in.masks.r * globals.look.x;
    let brow = in.masks.g;
    let clump = globals.look.w;
    let is_brow = DETAIL_BROW && brow > hair;
    let share = select(hair, brow, is_brow);
    // The brows' hairs lie closer: half as many again to a clump, so that
    // theirs span three pixels too. Their bands run the brow's length.
    var c = vec2<f32>(0.5);
    if (is_brow) {
        c = wide_bands(bc.x / (clump * 1.5), bc.y * 1.5, w.y / (clump * 1.5));
    } else if (DETAIL_HAIR) {
        c = wide_bands(hc.x / clump, hc.y * 0.5, w.x / clump);
    }
    var bare = 1.0 - strand_mean(1.0 - share);
    if (is_brow) {
        bare = 1.0 - strand_mean(1.0 - share) * share;
        for (var i = 1.0; i <= 4.0; i += 1.0) {
            bare *= 1.0 - strand_mean(mix(1.0 - share, 1.0, 0.15 + 0.55 * i / 4.0));
        }
    }
    // The brows a little denser than their mean: at this size their hairs
    // would read as dark specks, which the eye does not average away.
    let density = (1.0 - bare) * select(1.0, 1.5, is_brow);
    let cover = min(density * mix(1.0, c.x * 2.0, select(0.45, 0.6, is_brow)), 1.0);
    return vec4<f32>(cover * select(0.0, 1.0, share > 0.0), c.y, select(0.0, 1.0, is_brow), c.x);
}

@fragment
fn fs_shell(in: VsOutDetail) -> @location(0) vec4<f32> {
    let hc = in.strands.xy;
    let bc = in.strands.zw;
    let w = footprints(in);
    // Strands thin out toward the outer layers.
    let layer = in.layer;
    let h = hair_at(in, hc, bc, w, layer, 0.15 + 0.55 * layer);
    if (h.x < 0.5) {
        discard;
    }
    let n = normalize(in.normal);
    let ratio = mix(HAIR_OVER_SKIN, BROW_OVER_SKIN, h.z);
    // Darker toward the roots (the inner layers lie in the others' shade).
    let tone = (0.7 + 0.6 * h.y) * mix(0.55, 1.15, layer);
    let albedo = in.lit * ratio * tone * 1.6;
    let t = select(hair_tangent(in.flow, n), n, h.z > 0.5);
    var spec = hair_highlight(t, in.half_key, h.y, ratio * 6.0);
    spec *= 1.0 - h.z * 0.7;
    return finish(albedo + spec);
}

// Lashes: strands along the lid, tapering to their tips, each of its own
// length (an entry point of their own: a `discard` in the skin's would cost
// the whole skin its early depth test).
@fragment
fn fs_lashes(in: VsOutDetail) -> @location(0) vec4<f32> {
    let u = in.rest.x / LASH_SPACING;
    let cell = floor(u);
    let h = hash2(vec2<f32>(cell, 5.0));
    let along = in.masks.r;
    let x = abs(fract(u) - 0.5 - 0.25 * (h - 0.5)) * 2.0;
    let width = pow(max(1.0 - along / (0.55 + 0.45 * h), 0.0), 0.6);
    if (along > 0.12 && x > width) {
        discard;
    }
    return shade_pixel(in.lit, normalize(in.normal), in.half_key, in.half_fill);
}

@fragment
fn fs_detail(in: VsOutDetail) -> @location(0) vec4<f32> {
    var n = normalize(in.normal);
    var lips = 0.0;
    if (DETAIL_LIPS) {
        lips = smoothstep(0.8, 0.95, in.masks.b);
    }
    // The pits' shade (0 without pores).
    var pits = 0.0;
    if (DETAIL_PORES) {
        // Derivatives in uniform control flow (a pipeline constant).
        let relief = skin_relief(in.rest, lips);
        let dhx = dpdx(relief);
        let dhy = dpdy(relief);
        let dpx = dpdx(in.world);
        let dpy = dpdy(in.world);
        let footprint = length(dpx) + length(dpy);
        // The relief as a bump (surface gradient from screen derivatives),
        // faded where a pixel covers more than a few pores.
        let fade = 1.0 - smoothstep(0.0004, 0.0009, footprint);
        let r1 = cross(dpy, n);
        let r2 = cross(n, dpx);
        let det = dot(dpx, r1);
        let grad = sign(det) * (dhx * r1 + dhy * r2);
        let bumped = normalize(abs(det) * n - grad * fade * 1.0);
        n = select(n, bumped, abs(det) > 1e-14);
        pits = relief / PORE_DEPTH * 0.12 * fade;
    }
    var hair = 0.0;
    if (DETAIL_HAIR) {
        hair = in.masks.r * globals.look.x;
    }
    let brow = in.masks.g;
    // The scalp under the hair: strands lying on it, darkest at the roots.
    var lit = in.lit;
    var spec = vec3<f32>(0.0);
    // Strand coordinates and a pixel's width across them.
    let hc = in.strands.xy;
    let bc = in.strands.zw;
    let w = footprints(in);
    if (DETAIL_HAIR && hair > 0.0) {
        var h: vec3<f32>;
        // How much of the skin the hair hides.
        var hides = smoothstep(0.0, 0.5, hair);
        if (DETAIL_STRANDS) {
            h = hair_at(in, hc, bc, w, 0.0, 0.0);
        } else {
            let c = clumped_at(in, hc, bc, w);
            h = c.xyz;
            // Where the hair thins toward the skin, each clump ends at a
            // length of its own: the hairline breaks into tufts (the
            // strands' tips on the shells do it where they are drawn).
            hides = smoothstep(0.0, 0.65, hair + 0.25 * (c.w - 0.4) * (1.0 - hair));
        }
        // Darkest at the roots where the hair is dense; the thin hair at
        // the hairline in the strands' own tone.
        let tone = mix(0.35, 0.9 + 0.5 * h.y, max(h.x, 1.0 - hair));
        let scalp = in.lit * HAIR_OVER_SKIN * tone * 1.6;
        lit = mix(lit, scalp, hides);
        let t = hair_tangent(in.flow, n);
        spec = hair_highlight(t, in.half_key, h.y, HAIR_OVER_SKIN * 6.0) * hair * h.x;
    }
    // Brows: the hairs lying on the skin, over a faint shadow of their
    // roots.
    if (DETAIL_BROW && brow > 0.0) {
        var b: vec3<f32>;
        var cover: f32;
        var tone: f32;
        if (DETAIL_STRANDS) {
            b = hair_at(in, hc, bc, w, 0.0, 0.0);
            cover = b.x * brow;
            tone = 1.0 + 0.6 * b.y;
        } else {
            // The shells' hairs in the skin's layer, in their tones.
            b = clumped_at(in, hc, bc, w).xyz;
            cover = b.x;
            tone = 0.9 + 0.6 * b.y;
        }
        lit *= mix(vec3<f32>(1.0), BROW_OVER_SKIN * 4.0, 0.3 * brow);
        lit = mix(lit, in.lit * BROW_OVER_SKIN * tone, cover * b.z);
    }
    // Pits hold a little shadow.
    if (DETAIL_PORES) {
        lit *= 1.0 + pits;
    }
    // The skin's highlight, weighted per vertex (shade_detail_vertex).
    let key = pow16(max(dot(n, in.half_key), 0.0));
    let fill = pow16(max(dot(n, in.half_fill), 0.0));
    let key2 = key * key;
    var sheen = in.sheen.x * key + in.sheen.y * key2;
    if (DETAIL_LIPS) {
        sheen += in.sheen.z * key2 * key2;
    }
    let color = lit + globals.key_color.rgb * sheen + spec + globals.fill_color.rgb * (0.1 * fill);
    return finish(color);
}

// Clamps and encodes a linear colour as the target wants it.
fn finish(c: vec3<f32>) -> vec4<f32> {
    let color = min(c, vec3<f32>(1.0));
    if (ENCODE_SRGB) {
        return vec4<f32>(encode_srgb(color), 1.0);
    }
    return vec4<f32>(color, 1.0);
}
