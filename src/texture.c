/*
 * texture — stored textures and exact sampling (see texture.h).
 */
#include "texture.h"

#include <stdlib.h>
#include <string.h>

/* sRGB code c → linear, the exact curve (c/255 ≤ 0.04045: c/255/12.92,
 * else ((c/255 + 0.055)/1.055)^2.4) evaluated in double and rounded to
 * float once, written out so that no pow runs on any machine. */
static const float srgb_table[256] = {
    0.0f, 0.000303526991f, 0.000607053982f, 0.000910580973f, 0.00121410796f, 0.00151763496f,
    0.00182116195f, 0.00212468882f, 0.00242821593f, 0.0027317428f, 0.00303526991f, 0.00334653584f,
    0.00367650739f, 0.00402471703f, 0.00439144205f, 0.00477695325f, 0.00518151652f, 0.00560539169f,
    0.00604883302f, 0.00651209056f, 0.00699541019f, 0.00749903219f, 0.00802319311f, 0.00856812578f,
    0.00913405884f, 0.00972121768f, 0.010329823f, 0.0109600937f, 0.0116122449f, 0.012286488f,
    0.0129830325f, 0.0137020834f, 0.0144438436f, 0.0152085144f, 0.0159962941f, 0.0168073755f,
    0.0176419541f, 0.01850022f, 0.0193823613f, 0.0202885624f, 0.0212190095f, 0.0221738853f,
    0.0231533665f, 0.0241576321f, 0.0251868591f, 0.0262412224f, 0.0273208916f, 0.02842604f,
    0.0295568351f, 0.0307134446f, 0.0318960324f, 0.0331047662f, 0.0343398079f, 0.0356013142f,
    0.0368894488f, 0.0382043719f, 0.0395462364f, 0.0409151986f, 0.0423114114f, 0.043735031f,
    0.045186203f, 0.0466650873f, 0.0481718257f, 0.0497065671f, 0.0512694567f, 0.0528606474f,
    0.054480277f, 0.0561284907f, 0.0578054301f, 0.0595112368f, 0.0612460524f, 0.0630100146f,
    0.064803265f, 0.0666259378f, 0.0684781671f, 0.0703600943f, 0.0722718537f, 0.0742135718f,
    0.0761853829f, 0.078187421f, 0.0802198201f, 0.0822827071f, 0.0843762085f, 0.0865004584f,
    0.0886555836f, 0.0908417106f, 0.0930589661f, 0.0953074694f, 0.097587347f, 0.0998987257f,
    0.102241732f, 0.104616486f, 0.107023105f, 0.10946171f, 0.111932427f, 0.114435375f,
    0.116970666f, 0.119538426f, 0.122138776f, 0.124771819f, 0.127437681f, 0.130136475f,
    0.13286832f, 0.135633335f, 0.138431609f, 0.141263291f, 0.144128472f, 0.147027269f,
    0.149959788f, 0.152926147f, 0.155926466f, 0.158960834f, 0.162029371f, 0.165132195f,
    0.168269396f, 0.171441108f, 0.174647406f, 0.177888423f, 0.18116425f, 0.18447499f,
    0.187820777f, 0.191201687f, 0.194617838f, 0.198069319f, 0.20155625f, 0.205078736f,
    0.208636865f, 0.212230757f, 0.215860501f, 0.219526201f, 0.223227963f, 0.226965874f,
    0.230740055f, 0.23455058f, 0.238397568f, 0.242281124f, 0.246201321f, 0.25015828f,
    0.254152089f, 0.258182853f, 0.262250662f, 0.266355604f, 0.270497799f, 0.274677306f,
    0.278894275f, 0.283148736f, 0.287440836f, 0.291770637f, 0.296138257f, 0.300543785f,
    0.304987311f, 0.309468925f, 0.313988715f, 0.318546772f, 0.323143214f, 0.327778101f,
    0.332451522f, 0.337163627f, 0.341914415f, 0.346704066f, 0.351532608f, 0.356400132f,
    0.361306787f, 0.366252601f, 0.371237695f, 0.376262128f, 0.38132602f, 0.386429429f,
    0.391572475f, 0.396755219f, 0.401977777f, 0.407240212f, 0.412542611f, 0.417885065f,
    0.423267663f, 0.428690493f, 0.434153646f, 0.439657182f, 0.445201188f, 0.450785786f,
    0.456411034f, 0.462076992f, 0.467783809f, 0.473531485f, 0.479320168f, 0.48514995f,
    0.491020858f, 0.496932983f, 0.502886474f, 0.50888133f, 0.514917672f, 0.520995557f,
    0.527115107f, 0.533276379f, 0.539479494f, 0.545724452f, 0.55201143f, 0.558340371f,
    0.564711511f, 0.571124852f, 0.577580452f, 0.584078431f, 0.590618849f, 0.597201765f,
    0.603827357f, 0.610495567f, 0.617206573f, 0.623960376f, 0.630757153f, 0.637596846f,
    0.644479692f, 0.651405632f, 0.658374846f, 0.665387273f, 0.672443151f, 0.679542482f,
    0.686685324f, 0.693871737f, 0.701101899f, 0.708375752f, 0.715693474f, 0.723055124f,
    0.730460763f, 0.73791039f, 0.745404184f, 0.752942204f, 0.760524511f, 0.768151164f,
    0.775822222f, 0.783537805f, 0.791297913f, 0.799102724f, 0.806952238f, 0.814846575f,
    0.822785735f, 0.830769897f, 0.838799f, 0.846873224f, 0.854992628f, 0.863157213f,
    0.871367097f, 0.8796224f, 0.887923121f, 0.896269381f, 0.904661179f, 0.913098633f,
    0.921581864f, 0.930110872f, 0.938685715f, 0.947306514f, 0.955973327f, 0.964686275f,
    0.973445296f, 0.982250571f, 0.991102099f, 1.0f,
};

/* c / 255 rounded to float (the correctly rounded float quotient). */
static const float linear_table[256] = {
    0.0f, 0.00392156886f, 0.00784313772f, 0.0117647061f, 0.0156862754f, 0.0196078438f,
    0.0235294122f, 0.0274509806f, 0.0313725509f, 0.0352941193f, 0.0392156877f, 0.0431372561f,
    0.0470588244f, 0.0509803928f, 0.0549019612f, 0.0588235296f, 0.0627451017f, 0.0666666701f,
    0.0705882385f, 0.0745098069f, 0.0784313753f, 0.0823529437f, 0.0862745121f, 0.0901960805f,
    0.0941176489f, 0.0980392173f, 0.101960786f, 0.105882354f, 0.109803922f, 0.113725491f,
    0.117647059f, 0.121568628f, 0.125490203f, 0.129411772f, 0.13333334f, 0.137254909f,
    0.141176477f, 0.145098045f, 0.149019614f, 0.152941182f, 0.156862751f, 0.160784319f,
    0.164705887f, 0.168627456f, 0.172549024f, 0.176470593f, 0.180392161f, 0.184313729f,
    0.188235298f, 0.192156866f, 0.196078435f, 0.200000003f, 0.203921571f, 0.20784314f,
    0.211764708f, 0.215686277f, 0.219607845f, 0.223529413f, 0.227450982f, 0.23137255f,
    0.235294119f, 0.239215687f, 0.243137255f, 0.247058824f, 0.250980407f, 0.254901975f,
    0.258823544f, 0.262745112f, 0.266666681f, 0.270588249f, 0.274509817f, 0.278431386f,
    0.282352954f, 0.286274523f, 0.290196091f, 0.294117659f, 0.298039228f, 0.301960796f,
    0.305882365f, 0.309803933f, 0.313725501f, 0.31764707f, 0.321568638f, 0.325490206f,
    0.329411775f, 0.333333343f, 0.337254912f, 0.34117648f, 0.345098048f, 0.349019617f,
    0.352941185f, 0.356862754f, 0.360784322f, 0.36470589f, 0.368627459f, 0.372549027f,
    0.376470596f, 0.380392164f, 0.384313732f, 0.388235301f, 0.392156869f, 0.396078438f,
    0.400000006f, 0.403921574f, 0.407843143f, 0.411764711f, 0.41568628f, 0.419607848f,
    0.423529416f, 0.427450985f, 0.431372553f, 0.435294122f, 0.43921569f, 0.443137258f,
    0.447058827f, 0.450980395f, 0.454901963f, 0.458823532f, 0.4627451f, 0.466666669f,
    0.470588237f, 0.474509805f, 0.478431374f, 0.482352942f, 0.486274511f, 0.490196079f,
    0.494117647f, 0.498039216f, 0.501960814f, 0.505882382f, 0.509803951f, 0.513725519f,
    0.517647088f, 0.521568656f, 0.525490224f, 0.529411793f, 0.533333361f, 0.53725493f,
    0.541176498f, 0.545098066f, 0.549019635f, 0.552941203f, 0.556862772f, 0.56078434f,
    0.564705908f, 0.568627477f, 0.572549045f, 0.576470613f, 0.580392182f, 0.58431375f,
    0.588235319f, 0.592156887f, 0.596078455f, 0.600000024f, 0.603921592f, 0.607843161f,
    0.611764729f, 0.615686297f, 0.619607866f, 0.623529434f, 0.627451003f, 0.631372571f,
    0.635294139f, 0.639215708f, 0.643137276f, 0.647058845f, 0.650980413f, 0.654901981f,
    0.65882355f, 0.662745118f, 0.666666687f, 0.670588255f, 0.674509823f, 0.678431392f,
    0.68235296f, 0.686274529f, 0.690196097f, 0.694117665f, 0.698039234f, 0.701960802f,
    0.70588237f, 0.709803939f, 0.713725507f, 0.717647076f, 0.721568644f, 0.725490212f,
    0.729411781f, 0.733333349f, 0.737254918f, 0.741176486f, 0.745098054f, 0.749019623f,
    0.752941191f, 0.75686276f, 0.760784328f, 0.764705896f, 0.768627465f, 0.772549033f,
    0.776470602f, 0.78039217f, 0.784313738f, 0.788235307f, 0.792156875f, 0.796078444f,
    0.800000012f, 0.80392158f, 0.807843149f, 0.811764717f, 0.815686285f, 0.819607854f,
    0.823529422f, 0.827450991f, 0.831372559f, 0.835294127f, 0.839215696f, 0.843137264f,
    0.847058833f, 0.850980401f, 0.854901969f, 0.858823538f, 0.862745106f, 0.866666675f,
    0.870588243f, 0.874509811f, 0.87843138f, 0.882352948f, 0.886274517f, 0.890196085f,
    0.894117653f, 0.898039222f, 0.90196079f, 0.905882359f, 0.909803927f, 0.913725495f,
    0.917647064f, 0.921568632f, 0.925490201f, 0.929411769f, 0.933333337f, 0.937254906f,
    0.941176474f, 0.945098042f, 0.949019611f, 0.952941179f, 0.956862748f, 0.960784316f,
    0.964705884f, 0.968627453f, 0.972549021f, 0.97647059f, 0.980392158f, 0.984313726f,
    0.988235295f, 0.992156863f, 0.996078432f, 1.0f,
};

const float *tex_decode_table(bool srgb) {
    return srgb ? srgb_table : linear_table;
}

void tex_free(scene_texture *t) {
    free(t->texels);
    free(t->mips);
    memset(t, 0, sizeof *t);
}

illum_result tex_create(scene_texture *t, const illum_texture *d, const char **why) {
    memset(t, 0, sizeof *t);
    illum_sampler s = d->sampler;
    if (d->width < 1 || d->width > 16384 || d->height < 1 || d->height > 16384) {
        *why = "width and height must be 1 … 16384";
        return ILLUM_INVALID_ARGUMENT;
    }
    if (!d->rgba) {
        *why = "rgba is NULL";
        return ILLUM_INVALID_ARGUMENT;
    }
    if ((unsigned)s.wrap_s >= ILLUM_WRAP_COUNT || (unsigned)s.wrap_t >= ILLUM_WRAP_COUNT ||
        (unsigned)s.mag_filter > ILLUM_FILTER_LINEAR || (unsigned)s.min_filter >= ILLUM_FILTER_COUNT) {
        *why = "sampler: a wrap or filter out of range (mag_filter: nearest or linear)";
        return ILLUM_INVALID_ARGUMENT;
    }
    if (s.wrap_s == ILLUM_WRAP_DEFAULT) s.wrap_s = ILLUM_WRAP_REPEAT;
    if (s.wrap_t == ILLUM_WRAP_DEFAULT) s.wrap_t = ILLUM_WRAP_REPEAT;
    if (s.mag_filter == ILLUM_FILTER_DEFAULT) s.mag_filter = ILLUM_FILTER_LINEAR;
    if (s.min_filter == ILLUM_FILTER_DEFAULT) s.min_filter = ILLUM_FILTER_LINEAR_MIPMAP_LINEAR;
    t->sampler = s;
    t->srgb = d->srgb;
    t->decode = tex_decode_table(d->srgb);
    int w = d->width, h = d->height, levels = 1;
    t->w[0] = w, t->h[0] = h;
    size_t floats = 0;
    while (w > 1 || h > 1) {
        w = w > 1 ? w / 2 : 1, h = h > 1 ? h / 2 : 1;
        t->mip_off[levels] = floats;
        t->w[levels] = w, t->h[levels] = h;
        floats += 3 * (size_t)w * (size_t)h;
        levels++;
    }
    t->levels = levels;
    const size_t bytes = 4 * (size_t)d->width * (size_t)d->height;
    t->texels = malloc(bytes);
    t->mips = floats ? malloc(floats * sizeof(float)) : NULL;
    if (!t->texels || (floats && !t->mips)) {
        tex_free(t);
        return ILLUM_OUT_OF_MEMORY;
    }
    memcpy(t->texels, d->rgba, bytes);
    /* each level from the one above, decoded: the mean of 2 × 2 texels
     * summed in double in a fixed order, rounded to float once */
    for (int l = 1; l < levels; l++) {
        float *out = t->mips + t->mip_off[l];
        const int pw = t->w[l - 1], ph = t->h[l - 1];
        for (int j = 0; j < t->h[l]; j++)
            for (int i = 0; i < t->w[l]; i++) {
                const int i0 = 2 * i < pw ? 2 * i : pw - 1, i1 = 2 * i + 1 < pw ? 2 * i + 1 : pw - 1;
                const int j0 = 2 * j < ph ? 2 * j : ph - 1, j1 = 2 * j + 1 < ph ? 2 * j + 1 : ph - 1;
                float a[3], b[3], c[3], e[3];
                tex_fetch(t, l - 1, i0, j0, a), tex_fetch(t, l - 1, i1, j0, b);
                tex_fetch(t, l - 1, i0, j1, c), tex_fetch(t, l - 1, i1, j1, e);
                for (int k = 0; k < 3; k++)
                    out[3 * ((size_t)j * (size_t)t->w[l] + (size_t)i) + k] =
                        (float)((((double)a[k] + b[k]) + ((double)c[k] + e[k])) * 0.25);
            }
    }
    return ILLUM_OK;
}

float tex_log2(float x) {
    uint32_t bits;
    memcpy(&bits, &x, sizeof bits);
    int e = (int)((bits >> 23) & 0xff);
    if (e == 0) return -150.0f; /* subnormal: far below any LOD that matters */
    e -= 127;
    bits = (bits & 0x007fffffu) | 0x3f800000u;
    float m;
    memcpy(&m, &bits, sizeof m); /* [1, 2) */
    if (m > 1.41421356f) m *= 0.5f, e++; /* exact: [√½, √2) */
    /* log2 m = (2 / ln 2) atanh s, s = (m − 1)/(m + 1), |s| < 0.172: the
     * odd series to s⁹ leaves less than 1e-9 */
    const float s = (m - 1.0f) / (m + 1.0f), s2 = s * s;
    const float c1 = 2.88539008f, c3 = 0.961796694f, c5 = 0.577078016f, c7 = 0.412198583f,
                c9 = 0.320598898f;
    return (float)e + s * (c1 + s2 * (c3 + s2 * (c5 + s2 * (c7 + s2 * c9))));
}

/* ρ² = max(ρx², ρy²): λ = ½ log2 ρ². */
static inline float rho2(const scene_texture *t, const float d[4]) {
    const float w = (float)t->w[0], h = (float)t->h[0];
    const float ax = d[0] * w, bx = d[1] * h, ay = d[2] * w, by = d[3] * h;
    const float rx = ax * ax + bx * bx, ry = ay * ay + by * by;
    return rx > ry ? rx : ry;
}

static inline float lambda_of(float r) {
    if (!(r > 0.0f)) return r == 0.0f ? -150.0f : 0.0f; /* NaN: level 0, magnified */
    if (r > 3.4e38f) return 128.0f;
    return 0.5f * tex_log2(r);
}

float tex_lambda(const scene_texture *t, const float d[4]) {
    return lambda_of(rho2(t, d));
}

/* ⌊x⌋ of a float clamped to ±2³⁰ (NaN: 0), as an int. */
static inline int floor_i(float x) {
    if (!(x > -1073741824.0f)) x = x != x ? 0.0f : -1073741824.0f;
    if (x > 1073741824.0f) x = 1073741824.0f;
    int i = (int)x;
    return i - (x < (float)i);
}

static inline float clamp_coord(float x) {
    if (!(x > -1073741824.0f)) return x != x ? 0.0f : -1073741824.0f;
    return x > 1073741824.0f ? 1073741824.0f : x;
}

static inline int wrap(int i, int n, illum_wrap mode) {
    if ((unsigned)i < (unsigned)n) return i; /* inside: every mode's identity */
    switch (mode) {
    case ILLUM_WRAP_CLAMP: return i < 0 ? 0 : (i >= n ? n - 1 : i);
    case ILLUM_WRAP_MIRRORED_REPEAT: {
        int m = i % (2 * n);
        if (m < 0) m += 2 * n;
        return m < n ? m : 2 * n - 1 - m;
    }
    default: {
        int m = i % n;
        return m < 0 ? m + n : m;
    }
    }
}

static void sample_level(const scene_texture *t, int l, bool linear, float u, float v, float rgb[3]) {
    const int w = t->w[l], h = t->h[l];
    const illum_wrap ws = t->sampler.wrap_s, wt = t->sampler.wrap_t;
    const float x = clamp_coord(u * (float)w), y = clamp_coord(v * (float)h);
    if (!linear) {
        tex_fetch(t, l, wrap(floor_i(x), w, ws), wrap(floor_i(y), h, wt), rgb);
        return;
    }
    const float a = x - 0.5f, b = y - 0.5f;
    const int i = floor_i(a), j = floor_i(b);
    const float al = a - (float)i, be = b - (float)j;
    const int i0 = wrap(i, w, ws), i1 = wrap(i + 1, w, ws);
    const int j0 = wrap(j, h, wt), j1 = wrap(j + 1, h, wt);
    float t00[3], t10[3], t01[3], t11[3];
    tex_fetch(t, l, i0, j0, t00), tex_fetch(t, l, i1, j0, t10);
    tex_fetch(t, l, i0, j1, t01), tex_fetch(t, l, i1, j1, t11);
    const float ra = 1.0f - al, rb = 1.0f - be;
    for (int k = 0; k < 3; k++)
        rgb[k] = rb * (ra * t00[k] + al * t10[k]) + be * (ra * t01[k] + al * t11[k]);
}

void tex_sample(const scene_texture *t, float u, float v, float lambda, float rgb[3]) {
    const illum_filter min = t->sampler.min_filter;
    if (!(lambda > 0.0f)) {
        sample_level(t, 0, t->sampler.mag_filter == ILLUM_FILTER_LINEAR, u, v, rgb);
        return;
    }
    const int q = t->levels - 1;
    switch (min) {
    case ILLUM_FILTER_NEAREST:
    case ILLUM_FILTER_LINEAR:
        sample_level(t, 0, min == ILLUM_FILTER_LINEAR, u, v, rgb);
        return;
    case ILLUM_FILTER_NEAREST_MIPMAP_NEAREST:
    case ILLUM_FILTER_LINEAR_MIPMAP_NEAREST: {
        int d = 0;
        if (lambda > 0.5f) { /* ⌈λ + ½⌉ − 1 = ⌈λ − ½⌉, λ − ½ exact below 2²³ */
            const float c = lambda - 0.5f;
            d = c >= (float)q ? q : floor_i(c) + ((float)floor_i(c) < c);
        }
        sample_level(t, d > q ? q : d, min == ILLUM_FILTER_LINEAR_MIPMAP_NEAREST, u, v, rgb);
        return;
    }
    default: {
        const bool lin = min == ILLUM_FILTER_LINEAR_MIPMAP_LINEAR;
        if (lambda >= (float)q) {
            sample_level(t, q, lin, u, v, rgb);
            return;
        }
        const int d = floor_i(lambda);
        const float f = lambda - (float)d;
        float a[3], b[3];
        sample_level(t, d, lin, u, v, a);
        if (f == 0.0f) {
            memcpy(rgb, a, sizeof a);
            return;
        }
        sample_level(t, d + 1, lin, u, v, b);
        const float g = 1.0f - f;
        for (int k = 0; k < 3; k++) rgb[k] = g * a[k] + f * b[k];
        return;
    }
    }
}

void tex_uv(const int64_t e[3], const float dex[3], const float dey[3], const float inv_w[3],
            const float uv[3][2], float out[6]) {
    const float w0 = (float)e[0] * inv_w[0], w1 = (float)e[1] * inv_w[1], w2 = (float)e[2] * inv_w[2];
    const float inv = 1.0f / (w0 + w1 + w2);
    const float l0 = w0 * inv, l1 = w1 * inv, l2 = w2 * inv;
    const float gx[3] = {dex[0] * inv_w[0] * inv, dex[1] * inv_w[1] * inv, dex[2] * inv_w[2] * inv};
    const float gy[3] = {dey[0] * inv_w[0] * inv, dey[1] * inv_w[1] * inv, dey[2] * inv_w[2] * inv};
    for (int c = 0; c < 2; c++) {
        const float u = l0 * uv[0][c] + l1 * uv[1][c] + l2 * uv[2][c];
        const float d0 = uv[0][c] - u, d1 = uv[1][c] - u, d2 = uv[2][c] - u;
        out[c] = u;
        out[2 + c] = gx[0] * d0 + gx[1] * d1 + gx[2] * d2;
        out[4 + c] = gy[0] * d0 + gy[1] * d1 + gy[2] * d2;
    }
}

/* A texture of a material at a pixel: its uv set through its transform. */
static bool sample_ref(const scene_texture *textures, const illum_texture_ref *r, const float uv[2][6],
                       float rgb[3]) {
    if (!r->texture) return false;
    const scene_texture *t = &textures[r->texture - 1];
    const float *s = uv[r->texcoord];
    float u = s[0], v = s[1], d[4] = {s[2], s[3], s[4], s[5]};
    const float *m = r->transform;
    if (m[0] != 0.0f || m[1] != 0.0f || m[2] != 0.0f || m[3] != 0.0f || m[4] != 0.0f || m[5] != 0.0f) {
        u = m[0] * s[0] + m[2] * s[1] + m[4];
        v = m[1] * s[0] + m[3] * s[1] + m[5];
        d[0] = m[0] * s[2] + m[2] * s[3], d[1] = m[1] * s[2] + m[3] * s[3];
        d[2] = m[0] * s[4] + m[2] * s[5], d[3] = m[1] * s[4] + m[3] * s[5];
    }
    /* ρ² ≤ 1 is λ ≤ 0 (tex_log2 is exact at 1 and negative below):
     * magnification, no log2 needed */
    const float r2 = rho2(t, d);
    tex_sample(t, u, v, r2 <= 1.0f ? -1.0f : lambda_of(r2), rgb);
    return true;
}

float tex_shininess(float r) {
    r = r > 0.01f ? r : 0.01f; /* NaN too */
    const float r2 = r * r;
    const float n = 2.0f / (r2 * r2) - 2.0f;
    return n < 1.0f ? 1.0f : (n > 16384.0f ? 16384.0f : n);
}

void tex_material_at(const scene_texture *textures, const illum_material *m, const float uv[2][6],
                     const float *tint, tex_material *out) {
    float t[3], orm_r = 0.0f;
    const bool bc = m->base_color_texture.texture != 0, mr = m->metallic_roughness_texture.texture != 0;
    for (int c = 0; c < 3; c++) {
        out->ka[c] = m->ka[c], out->kd[c] = m->kd[c], out->ks[c] = m->ks[c];
        out->emissive[c] = m->emissive[c];
    }
    out->shininess = m->shininess;
    if (bc || mr) {
        float base[3] = {m->base_color[0], m->base_color[1], m->base_color[2]};
        float metal = m->metallic, rough = m->roughness;
        if (sample_ref(textures, &m->base_color_texture, uv, t))
            for (int c = 0; c < 3; c++) base[c] *= t[c];
        if (sample_ref(textures, &m->metallic_roughness_texture, uv, t))
            metal *= t[2], rough *= t[1], orm_r = t[0];
        const float dm = 1.0f - metal;
        const unsigned f = m->fixed;
        for (int c = 0; c < 3; c++) {
            if (!(f & ILLUM_FIXED_KD)) out->kd[c] = base[c] * dm;
            if (!(f & ILLUM_FIXED_KS)) out->ks[c] = 0.04f * dm + base[c] * metal;
            if (!(f & ILLUM_FIXED_KA)) out->ka[c] = out->kd[c];
        }
        if (!(f & ILLUM_FIXED_SHININESS)) out->shininess = tex_shininess(rough);
    }
    if (tint)
        for (int c = 0; c < 3; c++) out->ka[c] *= tint[c], out->kd[c] *= tint[c];
    /* occlusion shares its texture with metallic-roughness in most files
     * (glTF's ORM packing): the same sample, not sampled again */
    const illum_texture_ref *o = &m->occlusion_texture, *q = &m->metallic_roughness_texture;
    const bool shared = mr && o->texture == q->texture && o->texcoord == q->texcoord &&
                        memcmp(o->transform, q->transform, sizeof o->transform) == 0;
    if (shared ? (t[0] = orm_r, true) : sample_ref(textures, o, uv, t)) {
        const float occ = 1.0f + m->occlusion_texture.scale * (t[0] - 1.0f);
        for (int c = 0; c < 3; c++) out->ka[c] *= occ;
    }
    if (sample_ref(textures, &m->emissive_texture, uv, t))
        for (int c = 0; c < 3; c++) out->emissive[c] *= t[c];
    out->bent = sample_ref(textures, &m->normal_texture, uv, t);
    if (out->bent) {
        const float sc = m->normal_texture.scale;
        out->nmap[0] = (2.0f * t[0] - 1.0f) * sc;
        out->nmap[1] = (2.0f * t[1] - 1.0f) * sc;
        out->nmap[2] = 2.0f * t[2] - 1.0f;
    }
}
