#!/usr/bin/env python3
"""Writes the GeoTIFF and ESRI ASCII grid fixtures agvplan's tests read, then reads each back
with rasterio (GDAL) to check that an independent reader sees the same grid, CRS and corner.

Run from the repository root: python3 scripts/make_dem_fixtures.py
Sets up its own virtual environment (target/dem-venv) with numpy, tifffile and rasterio.

- instances/dem/jacksboro_fault_dem.tif: the shipped Jacksboro DEM (int16, strips, EPSG:4326,
  PixelIsArea, the tie point at the north-west corner), written by tifffile with the GeoTIFF
  tags set by hand from the .npz's own numbers, so it must give the same graph as the .npz.
- tests/fixtures/dem/utm16_tiled_f32.tif: a window of the same DEM as float32 in 64 x 64 tiles,
  deflate-compressed, on a UTM 16N grid of 80 m cells (nearest neighbour), with nodata cells
  (-9999 in GDAL_NODATA), written by rasterio/GDAL.
- tests/fixtures/dem/int32_transform.tif: int32 samples placed by a ModelTransformation matrix
  (EPSG:4326, PixelIsPoint), written by tifffile.
- tests/fixtures/dem/etrs_tm35fin.tif: a tiny grid in EPSG:3067, a CRS agvplan does not read.
- tests/fixtures/dem/small.asc (+ .prj, UTM 16N) and tests/fixtures/dem/local.asc (no .prj).
- tests/fixtures/dem/helsinki_synthetic.tif: a smooth synthetic float32 surface (EPSG:4326)
  covering the shipped OpenStreetMap test extract, for the OSM-on-DEM tests.
"""
import os
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
VENV = os.path.join(ROOT, "target", "dem-venv")
PY = os.path.join(VENV, "bin", "python")

if sys.prefix != VENV:
    if not os.path.exists(PY):
        subprocess.check_call([sys.executable, "-m", "venv", VENV])
        subprocess.check_call([PY, "-m", "pip", "install", "-q",
                               "numpy==2.0.2", "tifffile==2024.8.30", "rasterio==1.4.3"])
    os.execv(PY, [PY] + sys.argv)

import numpy as np  # noqa: E402
import rasterio  # noqa: E402
import tifffile  # noqa: E402
from rasterio.transform import from_origin  # noqa: E402
from rasterio.warp import reproject, Resampling  # noqa: E402

os.chdir(ROOT)
FIX = "tests/fixtures/dem"
os.makedirs(FIX, exist_ok=True)
npz = np.load("instances/dem/jacksboro_fault_dem.npz")
z = npz["elevation"]
dx, dy = float(npz["dx"]), float(npz["dy"])
west, north = float(npz["xmin"]), float(npz["ymin"])  # outer edges; row 0 is north


def geokeys(model, raster, key, code):
    # Header (version 1, revision 1.0, 3 keys), then (key, location 0, count 1, value).
    return [1, 1, 0, 3, 1024, 0, 1, model, 1025, 0, 1, raster, key, 0, 1, code]


def tags(scale=None, tie=None, matrix=None, keys=None, nodata=None):
    out = []
    if scale is not None:
        out.append((33550, "d", 3, scale, False))
    if tie is not None:
        out.append((33922, "d", 6, tie, False))
    if matrix is not None:
        out.append((34264, "d", 16, matrix, False))
    if keys is not None:
        out.append((34735, "H", len(keys), keys, False))
    if nodata is not None:
        out.append((42113, "s", 0, nodata, False))
    return out


# 1. The Jacksboro DEM as a GeoTIFF (strips).
tifffile.imwrite(
    "instances/dem/jacksboro_fault_dem.tif", z.astype(np.int16), photometric="minisblack",
    rowsperstrip=16,
    extratags=tags(scale=[dx, dy, 0.0], tie=[0, 0, 0, west, north, 0.0],
                   keys=geokeys(2, 1, 2048, 4326)))

# 2. A UTM window, tiled float32 with nodata, by GDAL.
src_transform = from_origin(west, north, dx, dy)
win = z[120:220, 140:260].astype(np.float32)
win_transform = from_origin(west + 140 * dx, north - 120 * dy, dx, dy)
from rasterio.warp import transform as warp_points  # noqa: E402
ex, ny = warp_points("EPSG:4326", "EPSG:32616", [west + 140 * dx], [north - 120 * dy])
utm_west, utm_north = round(ex[0] / 100) * 100 + 300.0, round(ny[0] / 100) * 100 - 300.0
dst_transform = from_origin(utm_west, utm_north, 80.0, 80.0)
dst = np.full((112, 112), -9999.0, dtype=np.float32)
reproject(win, dst, src_transform=win_transform, src_crs="EPSG:4326",
          dst_transform=dst_transform, dst_crs="EPSG:32616", dst_nodata=-9999.0,
          resampling=Resampling.nearest)
dst[5:12, 40:60] = -9999.0  # a hole inside the data, as LiDAR voids are
with rasterio.open(f"{FIX}/utm16_tiled_f32.tif", "w", driver="GTiff", width=112, height=112,
                   count=1, dtype="float32", crs="EPSG:32616", transform=dst_transform,
                   nodata=-9999.0, tiled=True, blockxsize=64, blockysize=64,
                   compress="deflate") as f:
    f.write(dst, 1)

# 3. int32 placed by a ModelTransformation (pixel-is-point: the matrix maps cell centres).
small = z[150:190, 180:230].astype(np.int32)
cx, cy = west + 180.5 * dx, north - 150.5 * dy
tifffile.imwrite(
    f"{FIX}/int32_transform.tif", small, photometric="minisblack",
    extratags=tags(matrix=[dx, 0, 0, cx, 0, -dy, 0, cy, 0, 0, 0, 0, 0, 0, 0, 1],
                   keys=geokeys(2, 2, 2048, 4326)))

# 4. An unsupported CRS.
with rasterio.open(f"{FIX}/etrs_tm35fin.tif", "w", driver="GTiff", width=4, height=4, count=1,
                   dtype="int16", crs="EPSG:3067",
                   transform=from_origin(385000.0, 6672000.0, 10.0, 10.0)) as f:
    f.write(np.arange(16, dtype=np.int16).reshape(4, 4) + 100, 1)

# 5. ESRI ASCII grids.
with rasterio.open(f"{FIX}/small.asc", "w", driver="AAIGrid", width=60, height=50, count=1,
                   dtype="float32", crs="EPSG:32616", nodata=-9999.0,
                   transform=dst_transform) as f:
    f.write(dst[:50, :60], 1)
with open(f"{FIX}/local.asc", "w") as f:
    f.write("ncols 30\nnrows 20\nxllcorner 0\nyllcorner 0\ncellsize 25\nNODATA_value -9999\n")
    yy, xx = np.mgrid[0:20, 0:30]
    for row in (100 + 3 * xx + 2 * yy + 5 * np.sin(xx / 3.0)):
        f.write(" ".join(f"{v:.2f}" for v in row) + "\n")
for aux in ("small.asc.aux.xml",):
    if os.path.exists(f"{FIX}/{aux}"):
        os.remove(f"{FIX}/{aux}")

# 6. A synthetic DEM under the OpenStreetMap test extract (bounds read by agvplan osm).
lon0, lon1, lat0, lat1 = 24.89, 24.99, 60.14, 60.20
step = 0.0005
cols, rows = int(round((lon1 - lon0) / step)), int(round((lat1 - lat0) / step))
yy, xx = np.mgrid[0:rows, 0:cols]
surface = (20 + 15 * np.sin(xx / 17.0) * np.cos(yy / 23.0) + 0.05 * yy).astype(np.float32)
tifffile.imwrite(
    f"{FIX}/helsinki_synthetic.tif", surface, photometric="minisblack",
    extratags=tags(scale=[step, step, 0.0], tie=[0, 0, 0, lon0, lat1, 0.0],
                   keys=geokeys(2, 1, 2048, 4326)))

# Read everything back with GDAL.
for path in ["instances/dem/jacksboro_fault_dem.tif", f"{FIX}/utm16_tiled_f32.tif",
             f"{FIX}/int32_transform.tif", f"{FIX}/etrs_tm35fin.tif", f"{FIX}/small.asc",
             f"{FIX}/helsinki_synthetic.tif"]:
    with rasterio.open(path) as f:
        band = f.read(1)
        print(f"{path}: {f.width}x{f.height} {f.dtypes[0]} crs={f.crs} "
              f"corner=({f.transform.c}, {f.transform.f}) cell=({f.transform.a}, {-f.transform.e}) "
              f"nodata={f.nodata} tiled={f.profile.get('tiled')} min={band.min()} max={band.max()}")
assert np.array_equal(tifffile.imread("instances/dem/jacksboro_fault_dem.tif"), z)
with rasterio.open("instances/dem/jacksboro_fault_dem.tif") as f:
    assert f.crs.to_epsg() == 4326
    assert (f.transform.c, f.transform.f, f.transform.a, -f.transform.e) == (west, north, dx, dy)
