"""The segmenter's loss: TubeNet's box/class loss, multi-class, plus a YOLOv8-style mask loss.

Box and class terms are those of assign_loss.py (task-aligned top-10 assignment, quality-aware
BCE with one-hot targets scaled by the normalised alignment, CIoU + L1 edges), on whatever
window size the batch has (training crops use their own anchor grid).

Flagged objects are not handed to the assignment (never positives); anchors whose centre lies
inside a flagged box and that are not positives of a labelled object get no class loss at all,
so the network is neither rewarded nor punished there (the COCO-ignore idea applied to training).

Mask term (YOLOv8-seg): for each positive anchor, BCE-with-logits between coef . protos and the
mask target of its ground-truth object on the stride-4 grid (seg_dataset.py), summed over the
grid cells touching that object's box and divided by their number (the box area), averaged over
the positives. Computed per object on its box window only: the full-grid product for every
positive would need ~100 MB per image at 640.
"""
import math

import torch
import torch.nn.functional as F

from .assign_loss import assign, ciou_xyxy, cxcywh_to_xyxy
from .model import make_grid
from .seg_dataset import MASK_STRIDE


class SegLoss:
    """Loss of a TubeSegNet batch; gains as in YOLOv8 (box 7.5, cls 0.5, mask --mask-gain)."""

    def __init__(self, box_gain=7.5, cls_gain=0.5, l1_gain=1.0, mask_gain=7.5):
        self.box_gain, self.cls_gain, self.l1_gain = box_gain, cls_gain, l1_gain
        self.mask_gain = mask_gain
        self.grids = {}

    def _grid(self, size):
        """Anchor centres [1, 2, N] and strides [1, 2, N] of a size x size window (cached)."""
        if size not in self.grids:
            self.grids[size] = make_grid(size)
        return self.grids[size]

    def __call__(self, model, imgs, gt, gt_mask, masks, ign, ign_mask):
        """Returns (total, box, cls, mask) losses (the last three detached)."""
        grid, stride2 = self._grid(imgs.shape[-1])
        xy, wh, logits, coefs, protos = model.raw_seg(imgs)
        wh = wh.clamp(max=8.0)  # keeps exp finite early on, as in DetLoss
        pbox = cxcywh_to_xyxy(model.decode_at(xy, wh, grid, stride2))          # [B, N, 4]
        logits = logits.permute(0, 2, 1)                                       # [B, N, C]
        g, st = grid[0].t(), stride2[0, 0]
        tbox, tscore, fg, gi = assign(logits.detach().sigmoid(), pbox.detach(), g, st, gt,
                                      gt_mask, return_index=True)
        tsum = tscore.sum().clamp(min=1.0)
        weight = self._class_weight(g, fg, ign, ign_mask)
        l_cls = (F.binary_cross_entropy_with_logits(logits, tscore, reduction='none') *
                 weight[..., None]).sum() / tsum
        if fg.any():
            w = tscore.sum(-1)[fg]
            l_box = ((1.0 - ciou_xyxy(pbox[fg], tbox[fg])) * w).sum() / tsum
            s = st.expand(fg.shape)[fg][:, None]
            l_l1 = (((pbox[fg] - tbox[fg]).abs() / s).sum(-1) * w).sum() / tsum
            l_mask = self._mask_loss(coefs, protos, fg, gi, gt, masks)
        else:
            l_box = l_l1 = l_mask = pbox.sum() * 0.0 + protos.sum() * 0.0 + coefs.sum() * 0.0
        loss = (self.box_gain * l_box + self.cls_gain * l_cls + self.l1_gain * l_l1 +
                self.mask_gain * l_mask)
        return loss, l_box.detach(), l_cls.detach(), l_mask.detach()

    @staticmethod
    def _class_weight(grid, fg, ign, ign_mask):
        """[B, N]: 0 for non-positive anchors centred inside a flagged box, else 1."""
        if not ign_mask.any():
            return torch.ones(fg.shape)
        ax, ay = grid[:, 0].view(1, 1, -1), grid[:, 1].view(1, 1, -1)
        x1, y1, x2, y2 = [ign[..., k:k + 1] for k in range(4)]
        inside = ((ax > x1) & (ax < x2) & (ay > y1) & (ay < y2) & ign_mask[..., None]).any(1)
        return (~(inside & ~fg)).float()

    @staticmethod
    def _mask_loss(coefs, protos, fg, gi, gt, masks):
        """Mean over positives of the box-normalised mask BCE (see the module docstring)."""
        q = MASK_STRIDE
        gh, gw = protos.shape[2], protos.shape[3]
        total, count = coefs.sum() * 0.0, 0
        for b in range(fg.shape[0]):
            anchors = torch.nonzero(fg[b]).flatten()
            if not len(anchors):
                continue
            owner = gi[b, anchors]
            for k in torch.unique(owner).tolist():
                sel = anchors[owner == k]
                x1, y1, x2, y2 = gt[b, k, 1:].tolist()
                # the grid cells touching the box (at least one)
                a0, b0 = min(int(math.floor(x1 / q)), gw - 1), min(int(math.floor(y1 / q)), gh - 1)
                a1, b1 = max(int(math.ceil(x2 / q)), a0 + 1), max(int(math.ceil(y2 / q)), b0 + 1)
                a1, b1 = min(a1, gw), min(b1, gh)
                p = protos[b, :, b0:b1, a0:a1].reshape(protos.shape[1], -1)      # [M, cells]
                pred = coefs[b][:, sel].t() @ p                                   # [P, cells]
                tgt = masks[b, k, b0:b1, a0:a1].reshape(1, -1).expand_as(pred)
                bce = F.binary_cross_entropy_with_logits(pred, tgt, reduction='none')
                total = total + bce.mean(1).sum()
                count += len(sel)
        return total / max(count, 1)
