#!/usr/bin/env python3
"""alignctl's frames against VTK's own CPU ray caster (tests/it_vtk.sh).

One asymmetric volume and one semi-transparent transfer function, rendered
from several views by `alignctl render --local` and by VTK's
vtkFixedPointVolumeRayCastMapper set up with DESIGN.md section 3's camera:
parallel projection, focal point at the volume's centre, position
centre + D*e, view up u, parallel scale H/2 (zoom 1: a pixel per world
unit), opacity unit distance 1, no shading, trilinear.  For every view:

  * PSNR over RGB of our frame against VTK's window >= --min-psnr (32 dB,
    issue 11's criterion);
  * the same with our frame passed through VTK's display step (below)
    >= --min-shown-psnr (42 dB): this compares the two ray casts
    themselves, and catches what 32 dB cannot: as is, a frame half a pixel
    off scores 32-35 dB here and the left-handed camera's 29-34 dB (half
    the views above 32; lighter transfer functions hide it entirely);
  * controls that must fail that check by --control-margin: our frame
    mirrored left to right, the frame of the left-handed camera of
    DESIGN.md's first version (the view from behind, mirrored: rays from
    the far side, so the depth order reversed, frames in the same place),
    and our frame half a pixel off in x and in y.

Plain Python 3 and VTK only (Debian's python3-vtk9 brings no numpy); run
it under a display, e.g. xvfb-run -a.

How VTK 9.1 treats the same inputs (Rendering/Volume/
vtkFixedPointVolumeRayCastMapper.cxx and its helpers, Rendering/
VolumeOpenGL2/vtkOpenGLRayCastImageDisplayHelper.cxx), and so the setup:
  * Pixel centres: ComputeRayInfo casts the ray of pixel x through
    x_ndc = (x + 0.5) / W * 2 - 1, so with parallel scale H/2 pixel (i, j),
    j from the top, looks at c + (i - (W-1)/2) r + ((H-1)/2 - j) u: DESIGN.md's
    convention.  Row 0 of what VTK reads back is the bottom one.
  * Samples: along the ray from the near clipping plane, every
    SampleDistance world units, within the voxel centres' box [0, n-1];
    trilinear in 15-bit fixed point, then classified (post-classification,
    as ours).
  * Opacity: the opacity table is corrected once per render to
    1 - (1 - a)^(SampleDistance / ScalarOpacityUnitDistance): DESIGN.md's
    1 - (1 - a)^ds with unit distance 1.
  * Tables: for float data, 32768 entries over the data's scalar range;
    the transfer function clamps beyond its points, as ours does.
  * Fixed point rounds every composite step up (+0x7fff >> 15), so VTK's
    colours grow by up to 2^-15 per sample: with SampleDistance 0.1 a
    uniform slab 27 units thick comes out 0.009 too bright in red (0.017 at
    0.05, 0.001 at 0.25).  Hence 0.25, where VTK's own sum is still fine
    for these smooth blobs.
  * Early termination below a remaining opacity of 0xff / 32768 (0.992
    accumulated); ours is off (--ert 0): at most 0.008 of a pixel.
  * Display: the ray-cast image (premultiplied, only the volume's bounding
    box plus 2 pixels) is drawn as a linearly filtered texture whose
    coordinates are inset half a texel at both ends of a quad of the same
    size: a stretch by N / (N - 1) with blending, up to half a pixel at the
    box's edges.  This, not the ray casting, is most of what separates the
    two frames as read back (39-41 dB as is, 45-52 dB shown through the same
    step; each ray caster is 46-52 dB from a fine-step Python reference).
  * RGB read back over a black background is our premultiplied colour, to
    8 bits.
"""
import argparse
import math
import os
import struct
import subprocess
import sys
import zlib

# --------------------------------------------------------------------------
# The scene

# Dimensions all different and the blobs placed off every symmetry plane:
# a mirrored, transposed or axis-swapped frame cannot agree.
NX, NY, NZ = 40, 34, 28
# Odd width and even height: pixel centres on and off the centre's grid.
W, H = 81, 64
# Blobs: centre (voxel index), radii, peak value.  Each is the super-Gaussian
# peak * exp(-d^4 / 2), d the distance in radii: smooth, yet flatter on top
# and thinner in the shell than a Gaussian, so that each blob shows its own
# colour and hides what is behind it, which the depth order must get right.
# Places as seen at yaw 0, from +z.
BLOBS = [
    ((14.0, 11.0, 9.0), (6.0, 6.0, 6.0), 0.95),    # red, low left, back
    ((24.0, 12.0, 16.0), (6.0, 6.0, 6.0), 0.42),   # blue, low right, middle
    ((17.0, 21.0, 17.0), (6.0, 6.0, 6.0), 0.68),   # green, high middle, front
    ((22.0, 18.0, 7.0), (5.0, 5.0, 5.0), 0.68),    # green, middle, back
    ((32.0, 26.0, 21.0), (3.0, 3.0, 3.0), 0.95),   # red dot, high right, front
    ((7.0, 27.0, 19.0), (3.5, 3.5, 6.0), 0.42),    # blue rod along z, high left, front
]
# value r g b a: a is the opacity of one world unit (DESIGN.md section 3),
# growing with the value so that the shells a blob's edge passes through
# are fainter than its core.
TF = [
    (0.00, 0.0, 0.0, 0.0, 0.00),
    (0.20, 0.0, 0.0, 1.0, 0.00),
    (0.42, 0.1, 0.3, 1.0, 0.20),
    (0.68, 0.1, 1.0, 0.2, 0.50),
    (0.90, 1.0, 0.15, 0.1, 0.90),
    (1.00, 1.0, 0.15, 0.1, 0.90),
]
# yaw pitch roll in degrees: axis-aligned, oblique, pitched both ways, from
# the top, and rolled.
VIEWS = [
    (0, 0, 0),
    (30, 0, 0),
    (90, 0, 0),
    (200, 0, 0),
    (40, 35, 0),
    (300, -60, 0),
    (0, 90, 0),
    (120, 20, 30),
]


def make_volume():
    """Float values x fastest (DESIGN.md's memory order and VTK's)."""
    vals = []
    for z in range(NZ):
        for y in range(NY):
            for x in range(NX):
                v = 0.0
                for (cx, cy, cz), (rx, ry, rz), peak in BLOBS:
                    d2 = ((x - cx) / rx) ** 2 + ((y - cy) / ry) ** 2 + ((z - cz) / rz) ** 2
                    v += peak * math.exp(-0.5 * d2 * d2)
                vals.append(min(v, 1.0))
    # VTK samples its tables over the data's range; the transfer function
    # clamps outside its points, so any range within them means the same.
    return vals


def write_nrrd(path, vals):
    hdr = ("NRRD0004\ntype: float\ndimension: 3\nsizes: %d %d %d\n"
           "spacings: 1 1 1\nendian: little\nencoding: raw\n\n" % (NX, NY, NZ))
    with open(path, "wb") as f:
        f.write(hdr.encode("ascii"))
        f.write(struct.pack("<%df" % len(vals), *vals))


def read_nrrd_data(path):
    """The raw little-endian floats after the header, as VTK will get them."""
    with open(path, "rb") as f:
        data = f.read()
    return data[data.index(b"\n\n") + 2:]


def write_tf(path):
    with open(path, "w") as f:
        f.write("# value r g b a (opacity of one world unit)\n")
        for p in TF:
            f.write(" ".join("%g" % x for x in p) + "\n")


def camera(yaw, pitch, roll):
    """e, r, u of DESIGN.md section 3, roll turning r toward u."""
    t, p, s = (math.radians(a) for a in (yaw, pitch, roll))
    e = (math.sin(t) * math.cos(p), math.sin(p), math.cos(t) * math.cos(p))
    r = (math.cos(t), 0.0, -math.sin(t))
    u = (-math.sin(t) * math.sin(p), math.cos(p), -math.cos(t) * math.sin(p))
    R = tuple(math.cos(s) * r[k] + math.sin(s) * u[k] for k in range(3))
    U = tuple(-math.sin(s) * r[k] + math.cos(s) * u[k] for k in range(3))
    return e, R, U


# --------------------------------------------------------------------------
# OpenEXR, the little of it alignctl writes: one scanline part, HALF or
# FLOAT channels, no/ZIPS/ZIP compression (OpenEXR file layout document).

def read_exr(path):
    with open(path, "rb") as f:
        b = f.read()
    if b[:4] != b"\x76\x2f\x31\x01":
        raise ValueError("%s: not OpenEXR" % path)
    if struct.unpack_from("<I", b, 4)[0] & 0x1e00:
        raise ValueError("%s: tiled, deep or multipart: not read here" % path)
    pos, attrs = 8, {}
    while b[pos] != 0:
        n = b.index(b"\0", pos)
        name = b[pos:n].decode()
        t = b.index(b"\0", n + 1)
        size = struct.unpack_from("<i", b, t + 1)[0]
        attrs[name] = b[t + 5:t + 5 + size]
        pos = t + 5 + size
    pos += 1
    chans, cl = [], attrs["channels"]
    i = 0
    while cl[i] != 0:
        n = cl.index(b"\0", i)
        ptype = struct.unpack_from("<i", cl, n + 1)[0]
        chans.append((cl[i:n].decode(), ptype))
        i = n + 1 + 16
    comp = attrs["compression"][0]
    x0, y0, x1, y1 = struct.unpack("<4i", attrs["dataWindow"])
    w, h = x1 - x0 + 1, y1 - y0 + 1
    lpc = {0: 1, 2: 1, 3: 16}.get(comp)
    if lpc is None:
        raise ValueError("%s: compression %d not read here" % (path, comp))
    nchunks = (h + lpc - 1) // lpc
    offsets = struct.unpack_from("<%dQ" % nchunks, b, pos)
    fmt = {1: ("e", 2), 2: ("f", 4)}
    img = {c: [0.0] * (w * h) for c, _ in chans}
    for off in offsets:
        y, size = struct.unpack_from("<ii", b, off)
        raw = b[off + 8:off + 8 + size]
        lines = min(lpc, y1 + 1 - y)
        want = lines * w * sum(fmt[p][1] for _, p in chans)
        if size < want:  # compressed (a chunk that would not shrink is kept raw)
            t = bytearray(zlib.decompress(raw))
            for k in range(1, len(t)):  # undo the predictor
                t[k] = (t[k - 1] + t[k] - 128) & 0xff
            half = (len(t) + 1) // 2  # undo the byte interleave
            raw = bytearray(len(t))
            raw[0::2] = t[:half]
            raw[1::2] = t[half:]
        q = 0
        for line in range(lines):
            row = (y - y0 + line) * w
            for c, p in chans:
                code, nb = fmt[p]
                img[c][row:row + w] = struct.unpack_from("<%d%s" % (w, code), raw, q)
                q += w * nb
    return w, h, img


# --------------------------------------------------------------------------
# VTK

def vtk_renderer(volume_bytes, sample_distance):
    """A function (yaw, pitch, roll) -> (RGB floats with rows from the top,
    the ray-cast image's origin and size in window pixels)."""
    # The OpenGL modules register the render window and the ray-cast
    # image display helper through VTK's object factories.
    import vtkmodules.vtkRenderingOpenGL2  # noqa: F401
    import vtkmodules.vtkRenderingVolumeOpenGL2  # noqa: F401
    from vtkmodules.vtkCommonDataModel import vtkPiecewiseFunction
    from vtkmodules.vtkIOImage import vtkImageImport
    from vtkmodules.vtkRenderingCore import (
        vtkColorTransferFunction, vtkRenderWindow, vtkRenderer, vtkVolume,
        vtkVolumeProperty, vtkWindowToImageFilter)
    from vtkmodules.vtkRenderingVolume import vtkFixedPointVolumeRayCastMapper

    if sys.byteorder != "little":  # the file is little-endian, VTK native
        import array
        a = array.array("f")
        a.frombytes(volume_bytes)
        a.byteswap()
        volume_bytes = a.tobytes()
    # vtkNrrdReader (9.1) reads a plain 4 x 3 x 2 float NRRD as a 3 x 2 x 1
    # image with the values moved, so the file's data is imported as it is
    # instead: voxel (x, y, z) at x + nx (y + ny z), VTK's order too; origin
    # 0, spacing 1, as the header says.
    imp = vtkImageImport()
    imp.SetDataScalarTypeToFloat()
    imp.SetNumberOfScalarComponents(1)
    imp.SetWholeExtent(0, NX - 1, 0, NY - 1, 0, NZ - 1)
    imp.SetDataExtentToWholeExtent()
    imp.SetDataSpacing(1, 1, 1)
    imp.SetDataOrigin(0, 0, 0)
    imp.CopyImportVoidPointer(volume_bytes, len(volume_bytes))
    imp.Update()

    ctf, otf = vtkColorTransferFunction(), vtkPiecewiseFunction()
    for v, r, g, b_, a in TF:
        ctf.AddRGBPoint(v, r, g, b_)
        otf.AddPoint(v, a)
    prop = vtkVolumeProperty()
    prop.SetColor(ctf)
    prop.SetScalarOpacity(otf)
    prop.SetScalarOpacityUnitDistance(1.0)
    prop.ShadeOff()
    prop.SetInterpolationTypeToLinear()

    mapper = vtkFixedPointVolumeRayCastMapper()
    mapper.SetInputConnection(imp.GetOutputPort())
    mapper.SetBlendModeToComposite()
    mapper.AutoAdjustSampleDistancesOff()
    mapper.LockSampleDistanceToInputSpacingOff()
    mapper.SetSampleDistance(sample_distance)
    mapper.SetImageSampleDistance(1.0)
    # More threads may differ in the last bits (the class says so).
    mapper.SetNumberOfThreads(1)
    vol = vtkVolume()
    vol.SetMapper(mapper)
    vol.SetProperty(prop)

    ren = vtkRenderer()
    ren.SetBackground(0, 0, 0)
    ren.AddVolume(vol)
    win = vtkRenderWindow()
    win.SetOffScreenRendering(1)
    win.SetMultiSamples(0)
    win.SetSize(W, H)
    win.AddRenderer(ren)

    c = ((NX - 1) / 2, (NY - 1) / 2, (NZ - 1) / 2)
    dist = 4 * math.sqrt(NX * NX + NY * NY + NZ * NZ)

    def rows_from_top(px, ncomp):
        out = [0.0] * (3 * W * H)
        for j in range(H):  # VTK's row 0 is the bottom one
            src = ncomp * W * (H - 1 - j)
            for i in range(W):
                for k in range(3):
                    out[3 * (W * j + i) + k] = px[src + ncomp * i + k] / 255.0
        return out

    def render(yaw, pitch, roll):
        e, _, u = camera(yaw, pitch, roll)
        cam = ren.GetActiveCamera()
        cam.ParallelProjectionOn()
        cam.SetFocalPoint(*c)
        cam.SetPosition(*(c[k] + dist * e[k] for k in range(3)))
        cam.SetViewUp(*u)
        cam.SetParallelScale(H / 2)
        ren.ResetCameraClippingRange()
        win.Render()
        grab = vtkWindowToImageFilter()
        grab.SetInput(win)
        grab.SetInputBufferTypeToRGB()
        grab.ReadFrontBufferOff()
        grab.Update()
        img = grab.GetOutput()
        if img.GetDimensions()[:2] != (W, H):
            raise RuntimeError("VTK read back %s, not %dx%d" % (img.GetDimensions(), W, H))
        # Where the mapper drew its ray-cast image: see shown_by_vtk().
        ri = mapper.GetRayCastImage()
        quad = (tuple(ri.GetImageOrigin()), tuple(ri.GetImageInUseSize()))
        return rows_from_top(bytes(memoryview(img.GetPointData().GetScalars())), 3), quad

    return render


# --------------------------------------------------------------------------
# Comparison

def psnr(a, b, mask=None):
    """Over RGB in [0, 1]; mask (per pixel) restricts it."""
    if mask is None:
        se, n = sum((x - y) ** 2 for x, y in zip(a, b)), len(a)
    else:
        se = sum((a[k] - b[k]) ** 2 for k in range(len(a)) if mask[k // 3])
        n = 3 * sum(mask)
    if n == 0 or se == 0:
        return float("inf")
    return 10 * math.log10(n / se)


def mirror(img):
    """Left to right: what a left-handed camera (the bug) would give."""
    out = [0.0] * len(img)
    for j in range(H):
        for i in range(W):
            s, d = 3 * (W * j + i), 3 * (W * j + W - 1 - i)
            out[d:d + 3] = img[s:s + 3]
    return out


def shown_by_vtk(img, quad):
    """img as VTK's display step would show it, were it the ray-cast image.

    vtkOpenGLRayCastImageDisplayHelper draws the ray-cast image of N x M
    pixels (origin (ox, oy) in the window, from the bottom left) as a
    texture on a quad of exactly N x M window pixels, but with texture
    coordinates inset by half a texel at both ends, and linear filtering:
    window pixel ox + k shows texel coordinate (k + 1/2)(N - 1)/N (texel
    centres at integers), a stretch by N / (N - 1) about the quad's centre
    with bilinear blending: up to half a pixel of displacement at the
    quad's edges.  Passing our frame through the same map compares the ray
    casts themselves, so a half-pixel error of ours cannot hide in it.
    """
    (ox, oy), (nx, ny) = quad
    out = [0.0] * (3 * W * H)

    def at(x, y):  # window coordinates, rows from the bottom
        x, y = min(x, W - 1), min(y, H - 1)
        k = 3 * (W * (H - 1 - y) + x)
        return img[k:k + 3]

    for y in range(oy, min(oy + ny, H)):
        qy = (y - oy + 0.5) * (ny - 1) / ny
        fy, wy = int(qy), qy - int(qy)
        for x in range(ox, min(ox + nx, W)):
            qx = (x - ox + 0.5) * (nx - 1) / nx
            fx, wx = int(qx), qx - int(qx)
            a, b = at(ox + fx, oy + fy), at(ox + fx + 1, oy + fy)
            c, d = at(ox + fx, oy + fy + 1), at(ox + fx + 1, oy + fy + 1)
            k = 3 * (W * (H - 1 - y) + x)
            for m in range(3):
                out[k + m] = ((1 - wy) * ((1 - wx) * a[m] + wx * b[m]) +
                              wy * ((1 - wx) * c[m] + wx * d[m]))
    return out


def centroid(img):
    """Colour-weighted centre (i, j) in pixels: a shift diagnostic."""
    sw = si = sj = 0.0
    for j in range(H):
        for i in range(W):
            k = 3 * (W * j + i)
            v = img[k] + img[k + 1] + img[k + 2]
            sw, si, sj = sw + v, si + v * i, sj + v * j
    return (si / sw, sj / sw) if sw > 0 else (float("nan"), float("nan"))


def our_frame(path, w):
    """RGB of an EXR frame w pixels wide, its first W x H pixels, clamped."""
    fw, fh, ch = read_exr(path)
    if fw != w or fh < H:
        raise ValueError("%s is %dx%d" % (path, fw, fh))
    out = [0.0] * (3 * W * H)
    for k, c in enumerate("RGB"):
        plane = ch[c]
        for j in range(H):
            out[3 * W * j + k:3 * W * (j + 1):3] = [min(max(x, 0.0), 1.0)
                                                   for x in plane[fw * j:fw * j + W]]
    return out


def write_ppm(path, img):
    with open(path, "wb") as f:
        f.write(b"P6\n%d %d\n255\n" % (W, H))
        f.write(bytes(int(min(max(x, 0), 1) * 255 + 0.5) for x in img))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--alignctl", default=os.environ.get("ALIGNCTL"))
    ap.add_argument("--dir", required=True, help="scratch directory (must exist)")
    ap.add_argument("--min-psnr", type=float, default=32.0,
                    help="our frame against VTK's window (issue 11's criterion)")
    ap.add_argument("--min-shown-psnr", type=float, default=42.0,
                    help="our frame shown through VTK's display step against VTK's window")
    ap.add_argument("--control-margin", type=float, default=4.0,
                    help="the controls (mirrored, left-handed, half a pixel off) must "
                    "fail the shown check by this many dB")
    ap.add_argument("--samples", type=int, default=4, help="alignctl --samples")
    ap.add_argument("--sample-distance", type=float, default=0.25,
                    help="VTK's SampleDistance in world units")
    ap.add_argument("--dump", action="store_true",
                    help="write each view's frames as PPM into --dir")
    o = ap.parse_args()
    if not o.alignctl:
        ap.error("--alignctl or $ALIGNCTL is needed")

    vol, tf, angles = (os.path.join(o.dir, n) for n in ("blobs.nrrd", "blobs.tf", "views"))
    write_nrrd(vol, make_volume())
    write_tf(tf)
    with open(angles, "w") as f:
        for v in VIEWS:
            f.write("%g %g %g\n" % v)
    # The frame itself, and one pixel wider and taller: their first W x H
    # pixels are the same views half a pixel to the left and up, the
    # off-by-half-pixel the strict comparison must catch.  EXR is linear
    # and premultiplied whatever the 8-bit outputs (PNG, PPM) encode.
    # And the view from behind, (yaw + 180, -pitch, -roll): its camera is
    # at -e with right -r and the same up, so mirrored it is what the
    # left-handed camera of DESIGN.md's first version drew (rays from the
    # far side, frames in the same place, the depth order reversed).
    behind = os.path.join(o.dir, "behind")
    with open(behind, "w") as f:
        for y, p, r in VIEWS:
            f.write("%g %g %g\n" % (y + 180, -p, -r))
    sizes = {"ours": (W, H), "halfx": (W + 1, H), "halfy": (W, H + 1), "behind": (W, H)}
    for name, (w, h) in sizes.items():
        cmd = [o.alignctl, "render", "--local", "--volume", vol, "--tf", tf,
               "--sampling", "trilinear", "--samples", str(o.samples), "--ert", "0",
               "--size", "%dx%d" % (w, h), "--angles", behind if name == "behind" else angles,
               "--exr-compression", "zip", "--out", os.path.join(o.dir, name + "%d.exr")]
        r = subprocess.run(cmd, stdin=subprocess.DEVNULL)
        if r.returncode != 0:
            print("FAIL: %s exited %d" % (" ".join(cmd), r.returncode))
            return 1

    render = vtk_renderer(read_nrrd_data(vol), o.sample_distance)
    fails = 0
    print("PSNR in dB over RGB, our frame against VTK's window:")
    print("  as is; shown through VTK's display step; the same where either is not black;")
    print("  and shown, controls that must fail: mirrored; the left-handed camera's;")
    print("  half a pixel off, x / y;")
    print("  colour centroid, ours - VTK's, in pixels")
    print("%-13s %6s %6s %6s %6s %6s %13s  %s" % ("yaw pitch rl", "as is", "shown", "fprint",
                                                "mirror", "left", "half x / y", "centroid"))
    for n, view in enumerate(VIEWS):
        f = {name: our_frame(os.path.join(o.dir, "%s%d.exr" % (name, n)), w)
             for name, (w, _) in sizes.items()}
        ours = f["ours"]
        theirs, quad = render(*view)
        shown = shown_by_vtk(ours, quad)
        mask = [max(ours[3 * p:3 * p + 3] + theirs[3 * p:3 * p + 3]) > 1.0 / 255
                for p in range(W * H)]
        p_raw, p_shown = psnr(ours, theirs), psnr(shown, theirs)
        p_fp = psnr(shown, theirs, mask)
        # The controls are judged as the strict check judges ours.
        p_mir = psnr(shown_by_vtk(mirror(ours), quad), theirs)
        p_old = psnr(shown_by_vtk(mirror(f["behind"]), quad), theirs)
        p_hx = psnr(shown_by_vtk(f["halfx"], quad), theirs)
        p_hy = psnr(shown_by_vtk(f["halfy"], quad), theirs)
        (ci, cj), (vi, vj) = centroid(ours), centroid(theirs)
        print("%-13s %6.2f %6.2f %6.2f %6.2f %6.2f %6.2f/%6.2f  %+.2f %+.2f" % (
            "%g %g %g" % view, p_raw, p_shown, p_fp, p_mir, p_old, p_hx, p_hy,
            ci - vi, cj - vj))
        if o.dump:
            for name, img in (("ours", ours), ("shown", shown), ("vtk", theirs)):
                write_ppm(os.path.join(o.dir, "%s%d.ppm" % (name, n)), img)
        # A frame nearly empty would agree with anything.
        if sum(mask) < W * H // 10 or max(theirs) < 0.2:
            print("FAIL: view %s: VTK's frame is nearly empty" % (view,))
            fails += 1
        if not p_raw >= o.min_psnr:
            print("FAIL: view %s: %.2f dB < %.1f" % (view, p_raw, o.min_psnr))
            fails += 1
        if not p_shown >= o.min_shown_psnr:
            print("FAIL: view %s: shown through VTK's display, %.2f dB < %.1f"
                  % (view, p_shown, o.min_shown_psnr))
            fails += 1
        # The checks must be able to fail: our frame mirrored (a wrong sign of
        # r), the left-handed camera's frame (the bug issue 11 fixed) and a
        # frame half a pixel off must all fail the shown check, clearly.
        bar = o.min_shown_psnr - o.control_margin
        for what, p in (("mirrored", p_mir), ("of the left-handed camera", p_old),
                        ("half a pixel off in x", p_hx), ("half a pixel off in y", p_hy)):
            if not p < bar:
                print("FAIL: view %s: our frame %s agrees with VTK (%.2f dB, not below "
                      "%.1f): this scene cannot tell" % (view, what, p, bar))
                fails += 1
    return 1 if fails else 0


if __name__ == "__main__":
    sys.exit(main())
