"""`baxter2048 read IMAGE...`: boards read from image files loaded with cv2; PyPI's cv2 beside the
core's Debian OpenCV in one process."""

import json
import subprocess
import sys

import numpy as np
import pytest
from baxter2048 import cli, read


@pytest.fixture(scope="module")
def labels(data_dir):
    return json.loads((data_dir / "web2048" / "labels.json").read_text())


def test_prints_the_board_and_its_confidence_and_writes_json(data_dir, labels, tmp_path, capsys):
    names = ["0013.png", "0048.png"]
    out = tmp_path / "read.json"
    assert cli.main(["read", *(str(data_dir / "web2048" / n) for n in names), "--json", str(out)]) == 0
    printed = capsys.readouterr().out
    records = json.loads(out.read_text())
    for name, rec in zip(names, records):
        assert rec["found"] and rec["values"] == labels[name], name
        assert np.array(rec["confidence"]).shape == (4, 4)
    # The printed board of 0013.png: its first row's values, each followed by its confidence.
    first_row = printed.splitlines()[1].split()
    assert [int(v) for v in first_row[0::2]] == labels["0013.png"][0]
    assert all(0.0 <= float(c.rstrip("?")) <= 1.0 for c in first_row[1::2])


def test_a_large_jpeg_photo_of_the_screen_is_shrunk_and_read(data_dir, labels, tmp_path):
    import cv2

    src = cv2.imread(str(data_dir / "web2048" / "0048.png"))
    h, w = src.shape[:2]
    # A camera's view: the screenshot tilted by a perspective warp on a grey desk, 4000 px wide.
    big = cv2.resize(src, None, fx=4000 / w, fy=4000 / w, interpolation=cv2.INTER_CUBIC)
    H, W = big.shape[:2]
    quad = np.float32([[0, 0], [W, 0], [W, H], [0, H]])
    tilted = quad + np.float32([[0.06 * W, 0.03 * H], [-0.02 * W, 0.0], [-0.05 * W, -0.02 * H], [0.01 * W, -0.04 * H]])
    photo = cv2.warpPerspective(big, cv2.getPerspectiveTransform(quad, tilted), (W, H), borderValue=(90, 90, 95))
    path = tmp_path / "photo.jpg"
    cv2.imwrite(str(path), photo, [cv2.IMWRITE_JPEG_QUALITY, 90])
    image = read.load_image(str(path))
    assert max(image.shape[:2]) == read.MAX_SIDE
    from baxter2048 import vision

    reading = vision.read_board(image)
    assert reading.found and reading.values.tolist() == labels["0048.png"]


def test_an_unreadable_file_is_named_and_fails(tmp_path, capsys):
    text = tmp_path / "notes.txt"
    text.write_text("not an image")
    assert cli.main(["read", str(text), str(tmp_path / "missing.png")]) == 1
    err = capsys.readouterr().err
    assert "notes.txt: not an image OpenCV can decode" in err and "missing.png: cannot be read" in err


@pytest.mark.parametrize("first", ["cv2", "core"])
def test_pypi_cv2_and_the_cores_debian_opencv_live_in_one_process(first, data_dir):
    # Either import order: both OpenCVs loaded, each working on the same image, giving the same pixels.
    image = str(data_dir / "web2048" / "0013.png")
    imports = ["import cv2", "from baxter2048 import vision"]
    code = "\n".join([
        *(imports if first == "cv2" else imports[::-1]),
        "import numpy as np, json",
        f"a = cv2.imread({image!r}); b = vision.load_bgr({image!r})",
        "blur_core = vision.gaussian_blur(b, 1.5)",
        "blur_cv2 = cv2.GaussianBlur(a, (0, 0), 1.5, borderType=cv2.BORDER_REFLECT)",
        "maps = open('/proc/self/maps').read()",
        "print(json.dumps({'same_pixels': bool(np.array_equal(a, b)),",
        "  'blur_diff': int(np.abs(blur_core.astype(int) - blur_cv2.astype(int)).max()),",
        "  'values': vision.read_board(a).values.tolist(),",
        "  'debian_core': any('/usr/lib/' in l and 'libopencv_core.so' in l for l in maps.splitlines()),",
        "  'cv2_from': cv2.__file__}))",
    ])
    out = json.loads(subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout)
    labels = json.loads((data_dir / "web2048" / "labels.json").read_text())
    assert out["debian_core"], "the core did not load Debian's libopencv_core"
    assert "site-packages" in out["cv2_from"]
    assert out["same_pixels"] and out["blur_diff"] <= 1
    assert out["values"] == labels["0013.png"]
