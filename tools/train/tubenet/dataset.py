"""The training data stream: cached images, deterministic augmentation, batches.

Every random draw is made from np.random.default_rng([seed, epoch, index]) (per item) or a
torch generator seeded from (seed, epoch) (batch order), so the stream does not depend on the
number of DataLoader workers.
"""
import math
import random

import cv2
import numpy as np
import torch

from .data import read_labels
from .preprocess import PAD_GREY, letterbox, to_tensor


def hsv_jitter(img, rng, hgain, sgain, vgain):
    """Random hue / saturation / value gains (1 +- gain) applied through lookup tables."""
    g = rng.uniform(-1, 1, 3) * np.array([hgain, sgain, vgain]) + 1
    hue, sat, val = cv2.split(cv2.cvtColor(img, cv2.COLOR_BGR2HSV))
    x = np.arange(256, dtype=np.float32)
    lut_h = ((x * g[0]) % 180).astype(np.uint8)
    lut_s = np.clip(x * g[1], 0, 255).astype(np.uint8)
    lut_v = np.clip(x * g[2], 0, 255).astype(np.uint8)
    hsv = cv2.merge((cv2.LUT(hue, lut_h), cv2.LUT(sat, lut_s), cv2.LUT(val, lut_v)))
    return cv2.cvtColor(hsv, cv2.COLOR_HSV2BGR)


class DetDataset(torch.utils.data.Dataset):
    """Images decoded once into RAM (BGR uint8 originals); each item is re-drawn per epoch.

    An item is (image tensor [3, S, S], float32 [M, 5] rows cls x1 y1 x2 y2 in input pixels,
    index). `epoch` and `geometric` are set by the training loop before each epoch."""

    def __init__(self, files, size, augment, seed, aug):
        self.files, self.size, self.augment, self.seed, self.aug = files, size, augment, seed, aug
        self.epoch = 0
        self.geometric = True  # scale/translate jitter; off for the last --fine-epochs
        self.images, self.labels = [], []
        for f in files:
            im = cv2.imread(f, cv2.IMREAD_COLOR)
            if im is None:
                raise IOError(f'cannot read {f}')
            self.images.append(im)
            self.labels.append(read_labels(f, im.shape[1], im.shape[0]))

    def __len__(self):
        return len(self.files)

    def __getitem__(self, i):
        if not self.augment:
            return self._plain_item(i)
        return self._augmented_item(i)

    def _plain_item(self, i):
        """The inference letterbox, no randomness."""
        img, lab = self.images[i], self.labels[i]
        out, r, (px, py) = letterbox(img, self.size)
        boxes = lab[:, 1:].copy() * r + np.array([px, py, px, py], np.float32)
        return to_tensor(out), np.concatenate([lab[:, :1], boxes], 1), i

    def _place(self, img, sc, tr):
        """Resizes and pastes the image on the grey canvas: jittered scale and offset while
        `geometric`, else exactly the inference letterbox. Returns (canvas, gain, ox, oy)."""
        S, a = self.size, self.aug
        h, w = img.shape[:2]
        if self.geometric:
            r = min(S / h, S / w) * (1 + a['scale'] * sc)
            nw, nh = int(round(w * r)), int(round(h * r))
            im = cv2.resize(img, (nw, nh), interpolation=cv2.INTER_LINEAR)
            ox = int(round((S - nw) / 2 + a['translate'] * tr[0] * S))
            oy = int(round((S - nh) / 2 + a['translate'] * tr[1] * S))
        else:  # exactly the inference letterbox
            im, r, (ox, oy) = letterbox(img, S)
            im = im[oy:oy + int(round(h * r)), ox:ox + int(round(w * r))]
            nh, nw = im.shape[:2]
        canvas = np.full((S, S, 3), PAD_GREY, np.uint8)
        x0, y0, x1, y1 = max(ox, 0), max(oy, 0), min(ox + nw, S), min(oy + nh, S)
        canvas[y0:y1, x0:x1] = im[y0 - oy:y1 - oy, x0 - ox:x1 - ox]
        return canvas, r, ox, oy

    def _augmented_item(self, i):
        """Scale/translate (while `geometric`), border crop of the boxes, h-flip, HSV jitter."""
        img, lab = self.images[i], self.labels[i]
        S, a = self.size, self.aug
        rng = np.random.default_rng([self.seed, self.epoch, i])
        sc, tr = rng.uniform(-1, 1), rng.uniform(-1, 1, 2)
        canvas, r, ox, oy = self._place(img, sc, tr)
        boxes = lab[:, 1:] * r + np.array([ox, oy, ox, oy], np.float32)
        bw0, bh0 = boxes[:, 2] - boxes[:, 0], boxes[:, 3] - boxes[:, 1]
        boxes = boxes.clip(0, S)
        bw, bh = boxes[:, 2] - boxes[:, 0], boxes[:, 3] - boxes[:, 1]
        # keep boxes still > 2 px and with > 10 % of their area left after the crop
        keep = (bw > 2) & (bh > 2) & (bw * bh > 0.1 * bw0 * bh0 + 1e-9)
        boxes, cls = boxes[keep], lab[keep, :1]
        if rng.random() < a['fliplr']:
            canvas = canvas[:, ::-1]
            boxes = np.stack([S - boxes[:, 2], boxes[:, 1], S - boxes[:, 0], boxes[:, 3]], 1)
        canvas = hsv_jitter(np.ascontiguousarray(canvas), rng, a['hsv_h'], a['hsv_s'], a['hsv_v'])
        target = np.concatenate([cls, boxes.reshape(-1, 4)], 1).astype(np.float32)
        return to_tensor(canvas), target, i


def collate(batch):
    """Stacks images; pads the label rows to [B, M, 5] with a validity mask [B, M]."""
    imgs = torch.stack([b[0] for b in batch])
    m = max([len(b[1]) for b in batch] + [1])
    t = torch.zeros(len(batch), m, 5)
    mask = torch.zeros(len(batch), m, dtype=torch.bool)
    for k, b in enumerate(batch):
        n = len(b[1])
        if n:
            t[k, :n] = torch.from_numpy(b[1])
            mask[k, :n] = True
    return imgs, t, mask, [b[2] for b in batch]


class EpochBatchSampler:
    """Deterministic shuffled batches: permutation drawn from a generator seeded (seed, epoch)."""

    def __init__(self, n, batch, seed, shuffle=True, drop_last=True):
        self.n, self.batch, self.seed = n, batch, seed
        self.shuffle, self.drop_last = shuffle, drop_last
        self.epoch = 0

    def __iter__(self):
        if self.shuffle:
            g = torch.Generator()
            g.manual_seed(self.seed * 100003 + self.epoch)
            order = torch.randperm(self.n, generator=g).tolist()
        else:
            order = list(range(self.n))
        end = (self.n // self.batch) * self.batch if self.drop_last else self.n
        for k in range(0, end, self.batch):
            yield order[k:k + self.batch]

    def __len__(self):
        return self.n // self.batch if self.drop_last else math.ceil(self.n / self.batch)


def worker_init(worker_id):
    """DataLoader worker set-up: one cv2 thread, global generators pinned.

    All per-item randomness comes from default_rng([seed, epoch, index]); this only pins the
    global generators in case a library uses them."""
    s = torch.initial_seed() % 2 ** 32
    np.random.seed(s)
    random.seed(s)
    cv2.setNumThreads(1)
