"""Small torch detectors whose ONNX exports have the structure of YOLOv8 / YOLO11 exports.

The test of tools/onnx_for_opencv.py exports these at every opset 11..17 (the
real Ultralytics files exist only at 12 and 17).  The model is tiny and random,
but it is built from the same kinds of blocks, so torch 1.13 emits the same
ONNX patterns:

* a backbone with stride-2 convolutions and SiLU, a split-and-concat block
  (``torch.split`` of a conv output -> Split), SPPF-style chained 5x5 max
  pools, an attention block (qkv conv, reshape, split, MatMul, Softmax,
  MatMul, depthwise positional conv), nearest 2x upsampling with concats;
* a decoupled detection head at strides 8, 16, 32: box branch with
  4 * reg_max distribution logits, class branch with a depthwise conv, all
  levels flattened and concatenated to [1, 4 * reg_max + C, N], split into box
  and class rows, a DFL (softmax over the bins, then a fixed 1x1 conv with
  weights 0..reg_max-1), the box decode (``chunk`` into left-top /
  right-bottom distances around anchor points, centre and size, times the
  stride of each anchor) and the sigmoid class scores: output [1, 4 + C, N]
  with cx, cy, w, h in input pixels.

Anchor points and strides are computed in ``forward`` from the feature map
sizes, so a static export turns them into constants (the [1, 2, N] anchors
and the [1, N] strides) and a dynamic export keeps the Range / meshgrid
arithmetic in the graph.

Run as a script to write the exports: ``make_yolo_heads.py OUT_DIR [--size S]``.
"""

import argparse
import os
import warnings

import torch
from torch import nn

STRIDES = (8, 16, 32)
OPSETS = tuple(range(11, 18))


class ConvAct(nn.Module):
    """Conv2d (with bias, 'same' padding) followed by SiLU unless act is False."""

    def __init__(self, c_in, c_out, k=1, s=1, groups=1, act=True):
        super().__init__()
        self.conv = nn.Conv2d(c_in, c_out, k, s, k // 2, groups=groups)
        self.act = nn.SiLU() if act else nn.Identity()

    def forward(self, x):
        return self.act(self.conv(x))


class SplitConcat(nn.Module):
    """1x1 conv, split into two halves, a residual 3x3 pair on the second, concat, 1x1 conv."""

    def __init__(self, c_in, c_out):
        super().__init__()
        self.half = c_out // 2
        self.cv1 = ConvAct(c_in, 2 * self.half)
        self.m = nn.Sequential(ConvAct(self.half, self.half, 3), ConvAct(self.half, self.half, 3))
        self.cv2 = ConvAct(3 * self.half, c_out)

    def forward(self, x):
        parts = list(self.cv1(x).split((self.half, self.half), 1))
        parts.append(parts[-1] + self.m(parts[-1]))
        return self.cv2(torch.cat(parts, 1))


class PoolPyramid(nn.Module):
    """Three chained 5x5 stride-1 max pools, concatenated with their input."""

    def __init__(self, c):
        super().__init__()
        self.cv1 = ConvAct(c, c // 2)
        self.pool = nn.MaxPool2d(5, 1, 2)
        self.cv2 = ConvAct(2 * c, c)

    def forward(self, x):
        levels = [self.cv1(x)]
        for _ in range(3):
            levels.append(self.pool(levels[-1]))
        return self.cv2(torch.cat(levels, 1))


class Attention(nn.Module):
    """Multi-head self-attention over the pixels of a feature map, plus a depthwise conv."""

    def __init__(self, c, heads=2):
        super().__init__()
        self.heads = heads
        self.head_dim = c // heads
        self.key_dim = self.head_dim // 2
        self.scale = self.key_dim ** -0.5
        self.qkv = ConvAct(c, c + 2 * self.key_dim * heads, act=False)
        self.pe = ConvAct(c, c, 3, groups=c, act=False)
        self.proj = ConvAct(c, c, act=False)

    def forward(self, x):
        b, c, h, w = x.shape
        qkv = self.qkv(x).view(b, self.heads, 2 * self.key_dim + self.head_dim, h * w)
        q, k, v = qkv.split((self.key_dim, self.key_dim, self.head_dim), 2)
        attn = ((q.transpose(-2, -1) @ k) * self.scale).softmax(-1)
        out = (v @ attn.transpose(-2, -1)).view(b, c, h, w) + self.pe(v.reshape(b, c, h, w))
        return x + self.proj(out)


class DistributionDecode(nn.Module):
    """Expected value of each box side's distribution over reg_max bins (a fixed 1x1 conv)."""

    def __init__(self, reg_max):
        super().__init__()
        self.reg_max = reg_max
        self.conv = nn.Conv2d(reg_max, 1, 1, bias=False).requires_grad_(False)
        bins = torch.arange(reg_max, dtype=torch.float32)
        self.conv.weight.data[:] = bins.view(1, reg_max, 1, 1)

    def forward(self, x):
        b, _, a = x.shape
        bins = x.view(b, 4, self.reg_max, a).transpose(2, 1).softmax(1)
        return self.conv(bins).view(b, 4, a)


class Detect(nn.Module):
    """Decoupled head over three levels with in-graph box decode: [1, 4 + C, N]."""

    def __init__(self, channels, classes, reg_max=8):
        super().__init__()
        self.classes = classes
        self.reg_max = reg_max
        self.box = nn.ModuleList(
            nn.Sequential(ConvAct(c, 16, 3), nn.Conv2d(16, 4 * reg_max, 1)) for c in channels)
        self.cls = nn.ModuleList(
            nn.Sequential(ConvAct(c, c, 3, groups=c), ConvAct(c, 16), nn.Conv2d(16, classes, 1))
            for c in channels)
        self.dfl = DistributionDecode(reg_max)

    def forward(self, features):
        rows = 4 * self.reg_max + self.classes
        flat = [torch.cat((box(f), cls(f)), 1).view(f.shape[0], rows, -1)
                for f, box, cls in zip(features, self.box, self.cls)]
        box, cls = torch.cat(flat, 2).split((4 * self.reg_max, self.classes), 1)
        anchors, strides = anchor_points(features)
        left_top, right_bottom = self.dfl(box).chunk(2, 1)
        x1y1 = anchors - left_top
        x2y2 = anchors + right_bottom
        boxes = torch.cat(((x1y1 + x2y2) / 2, x2y2 - x1y1), 1) * strides
        return torch.cat((boxes, cls.sigmoid()), 1)


def anchor_points(features):
    """Pixel centres of every feature cell in grid units, [1, 2, N], and their strides, [1, N]."""
    points, strides = [], []
    for feature, stride in zip(features, STRIDES):
        h, w = feature.shape[2:]
        xs = torch.arange(w, dtype=torch.float32) + 0.5
        ys = torch.arange(h, dtype=torch.float32) + 0.5
        grid_y, grid_x = torch.meshgrid(ys, xs, indexing="ij")
        points.append(torch.stack((grid_x, grid_y), -1).view(-1, 2))
        strides.append(torch.full((h * w, 1), float(stride)))
    return torch.cat(points).transpose(0, 1).unsqueeze(0), torch.cat(strides).transpose(0, 1)


class TinyYolo(nn.Module):
    """Backbone (strides 2..32), top-down neck and Detect head; input sizes multiples of 32."""

    def __init__(self, classes=3):
        super().__init__()
        self.stem = nn.Sequential(ConvAct(3, 8, 3, 2), ConvAct(8, 16, 3, 2), SplitConcat(16, 16))
        self.down3 = nn.Sequential(ConvAct(16, 16, 3, 2), SplitConcat(16, 16))
        self.down4 = nn.Sequential(ConvAct(16, 32, 3, 2), SplitConcat(32, 32))
        self.down5 = nn.Sequential(ConvAct(32, 32, 3, 2), PoolPyramid(32), Attention(32))
        self.up = nn.Upsample(scale_factor=2, mode="nearest")
        self.fuse4 = SplitConcat(64, 32)
        self.fuse3 = SplitConcat(48, 16)
        self.head = Detect((16, 32, 32), classes)

    def forward(self, x):
        p3 = self.down3(self.stem(x))
        p4 = self.down4(p3)
        p5 = self.down5(p4)
        n4 = self.fuse4(torch.cat((self.up(p5), p4), 1))
        n3 = self.fuse3(torch.cat((self.up(n4), p3), 1))
        return self.head([n3, n4, p5])


def build(seed=0, classes=3):
    """A TinyYolo with deterministic random weights, in eval mode."""
    torch.manual_seed(seed)
    model = TinyYolo(classes).eval()
    with torch.no_grad():  # spread the class logits so the sigmoid rows are not all 0.5
        for cls in model.head.cls:
            cls[-1].bias.uniform_(-2.0, 2.0)
    return model


def export(model, path, opset, size, dynamic=False):
    """torch.onnx.export of ``model`` on a [1, 3, size, size] input, as Ultralytics exports it."""
    x = torch.zeros(1, 3, size, size)
    axes = {"images": {0: "batch", 2: "height", 3: "width"}, "output0": {0: "batch", 2: "anchors"}}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        torch.onnx.export(model, x, path, opset_version=opset, input_names=["images"],
                          output_names=["output0"], do_constant_folding=True,
                          dynamic_axes=axes if dynamic else None)


def main():
    parser = argparse.ArgumentParser(description="Write TinyYolo ONNX exports at opsets 11..17.")
    parser.add_argument("out_dir")
    parser.add_argument("--size", type=int, default=64,
                        help="input height and width (a multiple of 32)")
    parser.add_argument("--dynamic", action="store_true",
                        help="export with dynamic batch, height and width")
    args = parser.parse_args()
    os.makedirs(args.out_dir, exist_ok=True)
    model = build()
    for opset in OPSETS:
        kind = "dynamic" if args.dynamic else "static"
        path = os.path.join(args.out_dir, f"tiny_yolo_{kind}_op{opset}.onnx")
        export(model, path, opset, args.size, args.dynamic)
        print(path)


if __name__ == "__main__":
    main()
