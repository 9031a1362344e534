#!/usr/bin/env python3
"""Write the small demonstration scenes of illum's scenes/ folder (glTF 2.0).

    python3 scenes/make_scenes.py [OUTDIR]      (default: the folder of this script)

Each scene shows one part of the model (SHADING.md) and one part of the glTF
reader; tests/test_scene_gltf.c renders every one of them against the
reference path. Standard library only; the output is deterministic.

  lambert-sphere.gltf  A matte sphere (ks = 0) with four glTF scenes, each
                       lit by one directional light from another angle
                       (front-left, above, behind = rim only, the eye).
                       External .bin, u16 indices.            --scene 0..3
  double-sided.gltf    A bent sheet drawn twice: double-sided on the left
                       (its back lit through the flipped normal), single-
                       sided on the right (back faces culled). Buffer as a
                       data URI; a point light with a range.
  mirrored.glb         An asymmetric faceted shape (no normals) and its
                       mirror image (scale -1 in x, a negative determinant:
                       glTF flips the winding); binary glTF. Scene 1 lights
                       both from the eye, on the mirror plane: a symmetric
                       image.                                    --scene 0..1
  lights.gltf          A floor and a sphere under a point light with a range
                       and a spot light with inner and outer cone; the floor
                       is a TRIANGLE_STRIP per row; perspective camera with an
                       infinite far plane (no zfar).
  ortho.gltf           Boxes and a disc (TRIANGLE_FAN) seen by an orthographic
                       camera; positions and normals interleaved in one
                       buffer view (byteStride 24); materials by the PBR
                       factors only (SHADING.md section 4), no extras.
"""

import base64
import json
import math
import os
import struct
import sys

FLOAT, USHORT, UINT = 5126, 5123, 5125
ARRAY_BUFFER, ELEMENT_ARRAY_BUFFER = 34962, 34963


def normalize(v):
    n = math.sqrt(sum(c * c for c in v))
    return [c / n for c in v]


def quat_from_to(a, b):
    """Unit quaternion [x, y, z, w] turning unit vector a onto unit vector b."""
    d = sum(x * y for x, y in zip(a, b))
    c = [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
    if d < -0.999999:  # opposite: any perpendicular axis
        c, w = ([0.0, 1.0, 0.0] if abs(a[0]) > 0.5 else [1.0, 0.0, 0.0]), 0.0
    else:
        w = 1.0 + d
    n = math.sqrt(sum(x * x for x in c) + w * w)
    return [c[0] / n, c[1] / n, c[2] / n, w / n]


def look_rotation(eye, target):
    """Quaternion turning a node's -Z toward target (up stays as near +Y as it can)."""
    f = normalize([t - e for t, e in zip(target, eye)])
    # Yaw about +Y then pitch about the new X: keeps the horizon level.
    yaw = math.atan2(-f[0], -f[2])
    pitch = math.asin(max(-1.0, min(1.0, f[1])))
    qy = [0.0, math.sin(yaw / 2), 0.0, math.cos(yaw / 2)]
    qx = [math.sin(pitch / 2), 0.0, 0.0, math.cos(pitch / 2)]
    x1, y1, z1, w1 = qy
    x2, y2, z2, w2 = qx
    return [w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
            w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2,
            w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2,
            w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2]


class Doc:
    """A glTF document and its one binary buffer."""

    def __init__(self, name):
        self.bin = bytearray()
        self.gltf = {'asset': {'version': '2.0', 'generator': 'illum scenes/make_scenes.py (%s)' % name},
                     'buffers': [], 'bufferViews': [], 'accessors': [], 'meshes': [],
                     'materials': [], 'nodes': [], 'scenes': [], 'scene': 0}

    def view(self, data, target=None, stride=None):
        while len(self.bin) % 4:
            self.bin.append(0)
        v = {'buffer': 0, 'byteOffset': len(self.bin), 'byteLength': len(data)}
        if target:
            v['target'] = target
        if stride:
            v['byteStride'] = stride
        self.bin.extend(data)
        self.gltf['bufferViews'].append(v)
        return len(self.gltf['bufferViews']) - 1

    def accessor(self, view, ctype, count, typ, offset=0, mn=None, mx=None):
        a = {'bufferView': view, 'componentType': ctype, 'count': count, 'type': typ}
        if offset:
            a['byteOffset'] = offset
        if mn is not None:
            a['min'], a['max'] = mn, mx
        self.gltf['accessors'].append(a)
        return len(self.gltf['accessors']) - 1

    def vec3(self, values):
        """A tightly packed float VEC3 accessor (with min/max for positions)."""
        flat = [c for v in values for c in v]
        view = self.view(struct.pack('<%df' % len(flat), *flat), ARRAY_BUFFER)
        f32 = lambda x: struct.unpack('<f', struct.pack('<f', x))[0]
        mn = [f32(min(v[c] for v in values)) for c in range(3)]
        mx = [f32(max(v[c] for v in values)) for c in range(3)]
        return self.accessor(view, FLOAT, len(values), 'VEC3', mn=mn, mx=mx)

    def indices(self, idx, ctype=None):
        if ctype is None:
            ctype = USHORT if max(idx) < 65535 else UINT
        fmt = '<%d%s' % (len(idx), 'H' if ctype == USHORT else 'I')
        view = self.view(struct.pack(fmt, *idx), ELEMENT_ARRAY_BUFFER)
        return self.accessor(view, ctype, len(idx), 'SCALAR')

    def material(self, **m):
        self.gltf['materials'].append(m)
        return len(self.gltf['materials']) - 1

    def mesh(self, prims, name=None):
        m = {'primitives': prims}
        if name:
            m['name'] = name
        self.gltf['meshes'].append(m)
        return len(self.gltf['meshes']) - 1

    def node(self, **n):
        self.gltf['nodes'].append(n)
        return len(self.gltf['nodes']) - 1

    def lights(self, lights):
        self.gltf.setdefault('extensionsUsed', []).append('KHR_lights_punctual')
        self.gltf['extensions'] = {'KHR_lights_punctual': {'lights': lights}}

    def camera(self, cam):
        self.gltf.setdefault('cameras', []).append(cam)
        return len(self.gltf['cameras']) - 1

    def finish(self):
        while len(self.bin) % 4:
            self.bin.append(0)
        for k in ('materials', 'meshes', 'scenes'):
            if not self.gltf[k]:
                del self.gltf[k]

    def write_gltf(self, path, embed=False):
        self.finish()
        if embed:
            uri = 'data:application/octet-stream;base64,' + base64.b64encode(bytes(self.bin)).decode()
        else:
            uri = os.path.splitext(os.path.basename(path))[0] + '.bin'
            with open(os.path.join(os.path.dirname(path), uri), 'wb') as f:
                f.write(self.bin)
        self.gltf['buffers'] = [{'byteLength': len(self.bin), 'uri': uri}]
        with open(path, 'w') as f:
            json.dump(self.gltf, f, indent=1)
            f.write('\n')

    def write_glb(self, path):
        self.finish()
        self.gltf['buffers'] = [{'byteLength': len(self.bin)}]
        js = json.dumps(self.gltf, separators=(',', ':')).encode()
        js += b' ' * (-len(js) % 4)
        total = 12 + 8 + len(js) + 8 + len(self.bin)
        with open(path, 'wb') as f:
            f.write(struct.pack('<4sII', b'glTF', 2, total))
            f.write(struct.pack('<I4s', len(js), b'JSON') + js)
            f.write(struct.pack('<I4s', len(self.bin), b'BIN\0') + bytes(self.bin))


def uv_sphere(stacks, r=1.0, centre=(0.0, 0.0, 0.0)):
    """Positions, normals, indices of a UV sphere as in BENCH.md (CCW from outside)."""
    pos, nrm, idx = [], [], []
    row = 2 * stacks + 1
    for k in range(stacks + 1):
        t = math.pi * k / stacks
        for l in range(2 * stacks + 1):
            p = 2.0 * math.pi * l / (2 * stacks)
            u = (math.sin(t) * math.cos(p), math.cos(t), -math.sin(t) * math.sin(p))
            nrm.append(u)
            pos.append(tuple(c + r * x for c, x in zip(centre, u)))
    for k in range(stacks):
        for l in range(2 * stacks):
            a, b = k * row + l, (k + 1) * row + l
            c, d = b + 1, a + 1
            if k != stacks - 1:
                idx += [a, b, c]
            if k != 0:
                idx += [a, c, d]
    return pos, nrm, idx


def illum_material(name, kd, ks, n, ka=None, double_sided=False):
    """A material with extras.illum (and PBR factors for other viewers)."""
    ex = {'kd': list(kd), 'ks': list(ks), 'shininess': n}
    if ka is not None:
        ex['ka'] = list(ka)
    return dict(name=name, doubleSided=double_sided,
                pbrMetallicRoughness={'baseColorFactor': list(kd) + [1.0], 'metallicFactor': 0.0,
                                      'roughnessFactor': (2.0 / (n + 2.0)) ** 0.25},
                extras={'illum': ex})


def lambert_sphere(out):
    d = Doc('lambert-sphere')
    pos, nrm, idx = uv_sphere(24)
    prim = {'attributes': {'POSITION': d.vec3(pos), 'NORMAL': d.vec3(nrm)},
            'indices': d.indices(idx, USHORT),
            'material': d.material(**illum_material('matte', [0.8, 0.8, 0.8], [0.0, 0.0, 0.0], 1.0))}
    sphere = d.node(name='sphere', mesh=d.mesh([prim], 'sphere'))
    cam = d.node(name='camera', camera=d.camera({'type': 'perspective', 'perspective': {
        'yfov': math.radians(30.0), 'znear': 0.5, 'zfar': 20.0}}), translation=[0.0, 0.0, 5.0])
    angles = [('front-left', [-1.0, 0.5, 1.0]), ('above', [0.0, 1.0, 0.0]),
              ('behind (rim)', [0.8, 0.5, -1.0]), ('the eye', [0.0, 0.0, 1.0])]
    lights = []
    for i, (name, to_light) in enumerate(angles):
        lights.append({'name': name, 'type': 'directional', 'color': [1.0, 1.0, 1.0], 'intensity': 1.0})
        travel = [-c for c in normalize(to_light)]
        ln = d.node(name='light ' + name, rotation=quat_from_to([0.0, 0.0, -1.0], travel),
                    extensions={'KHR_lights_punctual': {'light': i}})
        d.gltf['scenes'].append({'name': 'lit from ' + name, 'nodes': [sphere, cam, ln],
                                 'extras': {'illum': {'ambient': [0.02, 0.02, 0.02]}}})
    d.lights(lights)
    d.write_gltf(os.path.join(out, 'lambert-sphere.gltf'))


def double_sided(out):
    d = Doc('double-sided')
    # A sheet bent round +Y (radius 1) from angle -0.35 pi to pi: its front
    # faces look out, away from the axis, so the camera (at +Z) sees the
    # outside of the near end and the inside, the back faces, of the rest.
    n_a, n_y = 30, 6
    pos, nrm, idx = [], [], []
    for j in range(n_y + 1):
        y = -0.8 + 1.6 * j / n_y
        for i in range(n_a + 1):
            a = math.pi * (-0.35 + 1.35 * i / n_a)  # from in front of +X round the back to -X
            x, z = math.cos(a), -math.sin(a)
            pos.append((x, y, z))
            nrm.append((x, 0.0, z))
    row = n_a + 1
    for j in range(n_y):
        for i in range(n_a):
            a, b = j * row + i, j * row + i + 1
            c, e = b + row, a + row
            idx += [a, b, c, a, c, e]  # counter-clockwise seen from outside
    two = d.material(**illum_material('two-sided', [0.2, 0.6, 0.3], [0.3, 0.3, 0.3], 32.0,
                                      double_sided=True))
    one = d.material(**illum_material('one-sided', [0.6, 0.3, 0.2], [0.3, 0.3, 0.3], 32.0))
    attrs = {'POSITION': d.vec3(pos), 'NORMAL': d.vec3(nrm)}
    ind = d.indices(idx, USHORT)
    nodes = [d.node(name='double-sided', translation=[-1.2, 0.0, 0.0], mesh=d.mesh(
                 [{'attributes': attrs, 'indices': ind, 'material': two}], 'sheet two-sided')),
             d.node(name='single-sided', translation=[1.2, 0.0, 0.0], mesh=d.mesh(
                 [{'attributes': attrs, 'indices': ind, 'material': one}], 'sheet one-sided'))]
    d.lights([{'name': 'lamp', 'type': 'point', 'color': [1.0, 0.95, 0.9], 'intensity': 12.0,
               'range': 9.0}])
    nodes.append(d.node(name='lamp', translation=[0.0, 1.5, 2.5],
                        extensions={'KHR_lights_punctual': {'light': 0}}))
    nodes.append(d.node(name='camera', camera=d.camera({'type': 'perspective', 'perspective': {
        'yfov': math.radians(40.0), 'znear': 0.5, 'zfar': 30.0}}),
        translation=[0.0, 1.2, 4.5], rotation=look_rotation([0.0, 1.2, 4.5], [0.0, 0.0, -0.3])))
    d.gltf['scenes'].append({'nodes': nodes, 'extras': {'illum': {'ambient': [0.03, 0.03, 0.03]}}})
    d.write_gltf(os.path.join(out, 'double-sided.gltf'), embed=True)


def mirrored(out):
    d = Doc('mirrored')
    # An "L" prism: faceted (no normals), so flat, Gouraud and Phong all use
    # the face normal, which must point outward under the mirror too.
    outline = [(0, 0), (1, 0), (1, 0.3), (0.3, 0.3), (0.3, 1), (0, 1)]  # CCW in the xy plane
    depth = 0.4
    pos, idx = [], []

    def quad(a, b, c, e):
        base = len(pos)
        pos.extend([a, b, c, e])
        idx.extend([base, base + 1, base + 2, base, base + 2, base + 3])

    front = [(x, y, depth / 2) for x, y in outline]
    back = [(x, y, -depth / 2) for x, y in outline]
    # Caps: fan triangulations of the L (split into two convex parts).
    for cap, flip in ((front, False), (back, True)):
        for tri in ((0, 1, 2), (0, 2, 3), (0, 3, 4), (0, 4, 5)):
            t = [cap[i] for i in tri]
            if flip:
                t = [t[0], t[2], t[1]]
            base = len(pos)
            pos.extend(t)
            idx.extend([base, base + 1, base + 2])
    for i in range(len(outline)):
        j = (i + 1) % len(outline)
        quad(back[i], back[j], front[j], front[i])
    prim = {'attributes': {'POSITION': d.vec3(pos)}, 'indices': d.indices(idx, USHORT),
            'material': d.material(**illum_material('clay', [0.7, 0.55, 0.4], [0.2, 0.2, 0.2], 16.0))}
    mesh = d.mesh([prim], 'L prism')
    turn = quat_from_to([0.0, 0.0, 1.0], normalize([0.4, 0.3, 1.0]))
    nodes = [d.node(name='original', translation=[0.3, -0.5, 0.0], rotation=turn, mesh=mesh),
             # The mirror: scale -1 in x of a parent, the child as the original.
             d.node(name='mirror', scale=[-1.0, 1.0, 1.0],
                    children=[len(d.gltf['nodes']) + 1])]
    d.node(name='mirrored copy', translation=[0.3, -0.5, 0.0], rotation=turn, mesh=mesh)
    d.lights([{'name': 'key', 'type': 'directional', 'intensity': 1.0, 'color': [1.0, 1.0, 1.0]},
              {'name': 'fill', 'type': 'directional', 'intensity': 0.3, 'color': [0.6, 0.7, 1.0]},
              {'name': 'headlight', 'type': 'point', 'intensity': 30.0, 'color': [1.0, 1.0, 1.0]}])
    nodes.append(d.node(name='key', rotation=quat_from_to([0, 0, -1], normalize([0.5, -0.6, -1.0])),
                        extensions={'KHR_lights_punctual': {'light': 0}}))
    nodes.append(d.node(name='fill', rotation=quat_from_to([0, 0, -1], normalize([-0.7, 0.2, -0.5])),
                        extensions={'KHR_lights_punctual': {'light': 1}}))
    cam = d.node(name='camera', camera=d.camera({'type': 'perspective', 'perspective': {
        'yfov': math.radians(35.0), 'znear': 0.5, 'zfar': 20.0}}), translation=[0.0, 0.0, 5.0])
    d.gltf['scenes'].append({'name': 'key and fill', 'nodes': nodes + [cam]})
    # Scene 1: a light on the mirror plane, at the eye: the image is its own
    # mirror image (tests/test_scene_gltf.c checks that).
    head = d.node(name='headlight', translation=[0.0, 0.0, 5.0],
                  extensions={'KHR_lights_punctual': {'light': 2}})
    d.gltf['scenes'].append({'name': 'headlight', 'nodes': nodes[:2] + [head, cam]})
    d.write_glb(os.path.join(out, 'mirrored.glb'))


def lights(out):
    d = Doc('lights')
    # Floor: a 40 x 40 grid in y = 0, x and z in [-4, 4], one TRIANGLE_STRIP
    # per row of quads (normals +Y).
    n = 40
    pos, nrm = [], []
    for j in range(n + 1):
        for i in range(n + 1):
            pos.append((-4.0 + 8.0 * i / n, 0.0, -4.0 + 8.0 * j / n))
            nrm.append((0.0, 1.0, 0.0))
    floor_mat = d.material(**illum_material('floor', [0.6, 0.6, 0.6], [0.2, 0.2, 0.2], 24.0))
    attrs = {'POSITION': d.vec3(pos), 'NORMAL': d.vec3(nrm)}
    prims = []
    for j in range(n):
        strip = []
        for i in range(n + 1):  # (j, i), (j+1, i) alternate: CCW seen from +Y
            strip += [j * (n + 1) + i, (j + 1) * (n + 1) + i]
        prims.append({'attributes': attrs, 'indices': d.indices(strip, USHORT),
                      'material': floor_mat, 'mode': 5})
    floor = d.node(name='floor', mesh=d.mesh(prims, 'floor strips'))
    spos, snrm, sidx = uv_sphere(20, 0.6, (0.0, 0.6, 0.0))
    ball = d.node(name='ball', mesh=d.mesh([{
        'attributes': {'POSITION': d.vec3(spos), 'NORMAL': d.vec3(snrm)},
        'indices': d.indices(sidx, UINT),
        'material': d.material(**illum_material('ball', [0.2, 0.3, 0.8], [0.6, 0.6, 0.6], 64.0,
                                                ka=[0.0, 0.0, 0.0]))}], 'ball'))
    d.lights([{'name': 'bulb', 'type': 'point', 'color': [1.0, 0.8, 0.5], 'intensity': 6.0,
               'range': 5.0},
              {'name': 'spot', 'type': 'spot', 'color': [0.6, 0.8, 1.0], 'intensity': 40.0,
               'spot': {'innerConeAngle': 0.25, 'outerConeAngle': 0.45}}])
    bulb = d.node(name='bulb', translation=[-2.0, 1.0, 1.0],
                  extensions={'KHR_lights_punctual': {'light': 0}})
    spot_at, spot_to = [2.5, 4.0, 0.5], [1.5, 0.0, -0.5]
    spot = d.node(name='spot', translation=spot_at,
                  rotation=quat_from_to([0.0, 0.0, -1.0], normalize([t - a for t, a in zip(spot_to, spot_at)])),
                  extensions={'KHR_lights_punctual': {'light': 1}})
    eye = [0.0, 3.5, 7.0]
    cam = d.node(name='camera', translation=eye, rotation=look_rotation(eye, [0.0, 0.3, 0.0]),
                 camera=d.camera({'type': 'perspective', 'perspective': {
                     'yfov': math.radians(45.0), 'znear': 0.1}}))  # no zfar: infinite
    d.gltf['scenes'].append({'nodes': [floor, ball, bulb, spot, cam],
                             'extras': {'illum': {'ambient': [0.01, 0.01, 0.01]}}})
    d.write_gltf(os.path.join(out, 'lights.gltf'))


def ortho(out):
    d = Doc('ortho')
    # One unit box, flat faces: 24 vertices, position and normal interleaved.
    faces = [((1, 0, 0), (0, 1, 0)), ((-1, 0, 0), (0, 1, 0)), ((0, 1, 0), (0, 0, 1)),
             ((0, -1, 0), (0, 0, 1)), ((0, 0, 1), (1, 0, 0)), ((0, 0, -1), (1, 0, 0))]
    inter, idx = [], []
    for nrm, u in faces:
        v = [nrm[1] * u[2] - nrm[2] * u[1], nrm[2] * u[0] - nrm[0] * u[2], nrm[0] * u[1] - nrm[1] * u[0]]
        base = len(inter)
        for su, sv in ((-1, -1), (1, -1), (1, 1), (-1, 1)):  # CCW seen along -nrm (from outside)
            p = [0.5 * (nrm[c] + su * u[c] + sv * v[c]) for c in range(3)]
            inter.append(p + list(nrm))
        idx += [base, base + 1, base + 2, base, base + 2, base + 3]
    flat = [c for e in inter for c in e]
    view = d.view(struct.pack('<%df' % len(flat), *flat), ARRAY_BUFFER, stride=24)
    a_pos = d.accessor(view, FLOAT, 24, 'VEC3', 0, [-0.5] * 3, [0.5] * 3)
    a_nrm = d.accessor(view, FLOAT, 24, 'VEC3', 12)
    a_idx = d.indices(idx, USHORT)
    # Materials from the PBR factors alone (SHADING.md section 4).
    mats = [d.material(name='plastic', pbrMetallicRoughness={
                'baseColorFactor': [0.8, 0.2, 0.2, 1.0], 'metallicFactor': 0.0, 'roughnessFactor': 0.4}),
            d.material(name='brass', pbrMetallicRoughness={
                'baseColorFactor': [1.0, 0.78, 0.34, 1.0], 'metallicFactor': 0.6, 'roughnessFactor': 0.3}),
            d.material(name='rough', pbrMetallicRoughness={
                'baseColorFactor': [0.3, 0.5, 0.8, 1.0], 'metallicFactor': 0.2, 'roughnessFactor': 0.9})]
    box = [d.mesh([{'attributes': {'POSITION': a_pos, 'NORMAL': a_nrm}, 'indices': a_idx,
                    'material': m}], 'box') for m in mats]
    # A disc as one TRIANGLE_FAN in y = 0, facing +Y (not indexed).
    k = 32
    disc = [(0.0, 0.0, 0.0)] + [(math.cos(2 * math.pi * i / k), 0.0, -math.sin(2 * math.pi * i / k))
                                for i in range(k + 1)]
    dmesh = d.mesh([{'attributes': {'POSITION': d.vec3(disc), 'NORMAL': d.vec3([(0.0, 1.0, 0.0)] * len(disc))},
                     'mode': 6, 'material': d.material(name='base', pbrMetallicRoughness={
                         'baseColorFactor': [0.5, 0.5, 0.5, 1.0], 'metallicFactor': 0.0,
                         'roughnessFactor': 1.0})}], 'disc')
    nodes = [d.node(name='disc', scale=[2.2, 1.0, 2.2], mesh=dmesh),
             d.node(name='box 0', translation=[-1.2, 0.5, 0.3], mesh=box[0]),
             d.node(name='box 1', translation=[0.2, 0.4, -0.6], scale=[0.8, 0.8, 0.8],
                    rotation=quat_from_to([1, 0, 0], normalize([1.0, 0.0, 1.0])), mesh=box[1]),
             d.node(name='box 2', translation=[1.1, 0.35, 0.8], scale=[0.7, 0.7, 0.7], mesh=box[2])]
    d.lights([{'name': 'sun', 'type': 'directional', 'intensity': 1.5, 'color': [1.0, 0.97, 0.9]}])
    nodes.append(d.node(name='sun', rotation=quat_from_to([0, 0, -1], normalize([-0.4, -1.0, -0.6])),
                        extensions={'KHR_lights_punctual': {'light': 0}}))
    eye = [4.0, 4.0, 4.0]
    nodes.append(d.node(name='camera', translation=eye, rotation=look_rotation(eye, [0.0, 0.3, 0.0]),
                        camera=d.camera({'type': 'orthographic', 'orthographic': {
                            'xmag': 3.2, 'ymag': 1.8, 'znear': 0.5, 'zfar': 15.0}})))
    d.gltf['scenes'].append({'nodes': nodes, 'extras': {'illum': {'ambient': [0.05, 0.05, 0.06]}}})
    d.write_gltf(os.path.join(out, 'ortho.gltf'))


def main():
    out = sys.argv[1] if len(sys.argv) > 1 else os.path.dirname(os.path.abspath(__file__))
    os.makedirs(out, exist_ok=True)
    for make in (lambert_sphere, double_sided, mirrored, lights, ortho):
        make(out)
    print('wrote 5 scenes to %s' % out)


if __name__ == '__main__':
    main()
