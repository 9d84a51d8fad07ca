"""The segmenter's training run: data set-up, trainer, epoch loop, log, evaluation, export.

Reuses train.py's seeding, AdamW set-up, warm-up + cosine schedule and weight EMA unchanged;
only the batch layout (masks, flagged boxes) and the metrics differ from the detector's.
"""
import sys
import time

import numpy as np
import torch

from .dataset import EpochBatchSampler, worker_init
from .export import sha256
from .seg_dataset import SegDataset, seg_collate
from .seg_eval import evaluate_seg_torch
from .seg_export import bench_seg_cv2, check_seg_onnx_cv2, export_seg_onnx
from .seg_loss import SegLoss
from .train import AUG, Trainer, TrainLog, fmt_time

LOG_FIELDS = ['epoch', 'loss', 'box_loss', 'cls_loss', 'mask_loss', 'lr', 'epoch_s',
              'elapsed_s', 'val_box_AP50', 'val_box_AP50_95', 'val_mask_AP50',
              'val_mask_AP50_95']


def make_seg_train_data(args, items):
    """The cached training set, its batch sampler and the DataLoader keyword arguments."""
    t0 = time.time()
    ds = SegDataset(items, args.imgsz, args.crop, not args.no_aug, args.seed, AUG)
    print(f'cached {len(ds)} train images in {time.time() - t0:.1f} s', flush=True)
    sampler = EpochBatchSampler(len(ds), args.batch, args.seed, shuffle=True,
                                drop_last=len(ds) >= args.batch)
    kw = dict(batch_sampler=sampler, collate_fn=seg_collate, num_workers=args.workers)
    if args.workers:
        kw.update(worker_init_fn=worker_init, persistent_workers=False)
    return ds, sampler, kw


class SegTrainer(Trainer):
    """Trainer with the segmentation loss and batch layout (optimiser, schedule, EMA as is)."""

    def __init__(self, model, args, iters_per_epoch):
        super().__init__(model, args, iters_per_epoch)
        self.crit = SegLoss(mask_gain=args.mask_gain)

    def train_epoch(self, loader, epoch):
        """One pass; returns the summed (loss, box, cls, mask) and the batch count."""
        model, opt = self.model, self.opt
        model.train()
        sums, nb = np.zeros(4), 0
        for imgs, gt, gmask, masks, ign, imask, _ in loader:
            for g in opt.param_groups:
                g['lr'] = self.lr_at(self.it)
            parts = self.crit(model, imgs, gt, gmask, masks, ign, imask)
            opt.zero_grad(set_to_none=True)
            parts[0].backward()
            torch.nn.utils.clip_grad_norm_(model.parameters(), 10.0)
            opt.step()
            self.ema.update(model)
            self.it += 1
            nb += 1
            sums += [float(p) for p in parts]
            if not np.isfinite(float(parts[0])):
                sys.exit(f'non-finite loss at epoch {epoch + 1}, iteration {self.it}')
        return sums, nb


class SegTrainLog(TrainLog):
    """train_log.csv with the segmenter's columns."""

    def __init__(self, path):
        super().__init__(path, LOG_FIELDS)


def val_columns(m):
    return {'val_box_AP50': m['box']['AP50'], 'val_box_AP50_95': m['box']['AP50_95'],
            'val_mask_AP50': m['mask']['AP50'], 'val_mask_AP50_95': m['mask']['AP50_95']}


def val_text(m):
    return (f'val box AP50 {m["box"]["AP50"]:.4f} AP50-95 {m["box"]["AP50_95"]:.4f}  '
            f'mask AP50 {m["mask"]["AP50"]:.4f} AP50-95 {m["mask"]["AP50_95"]:.4f}')


def fit(trainer, ds, sampler, loader_kw, args, val_gts, nc, names, log):
    """All epochs (val every --eval-every, not at the last); returns the training seconds."""
    t_train = time.time()
    for epoch in range(args.epochs):
        ds.epoch = sampler.epoch = epoch
        ds.geometric = epoch < args.epochs - args.fine_epochs
        loader = torch.utils.data.DataLoader(ds, **loader_kw)
        te = time.time()
        sums, nb = trainer.train_epoch(loader, epoch)
        dt = time.time() - te
        elapsed = time.time() - t_train
        eta = elapsed / (epoch + 1) * (args.epochs - epoch - 1)
        s = sums / max(nb, 1)
        row = dict(epoch=epoch + 1, loss=s[0], box_loss=s[1], cls_loss=s[2], mask_loss=s[3],
                   lr=trainer.lr_at(trainer.it - 1), epoch_s=dt, elapsed_s=elapsed)
        msg = (f'epoch {epoch + 1:3d}/{args.epochs}  loss {s[0]:.4f} (box {s[1]:.4f} '
               f'cls {s[2]:.4f} mask {s[3]:.4f})  lr {row["lr"]:.2e}  {dt:.1f} s  '
               f'ETA {fmt_time(eta)}')
        last = epoch + 1 == args.epochs
        if args.eval_every and (epoch + 1) % args.eval_every == 0 and not last:
            m = evaluate_seg_torch(trainer.ema.ema, val_gts, args.imgsz, nc, names)
            row.update(val_columns(m))
            msg += '  ' + val_text(m)
        print(msg, flush=True)
        log.write({k: (float(v) if isinstance(v, np.floating) else v) for k, v in row.items()})
    return time.time() - t_train


def final_eval(model, val_gts, args, nc, names, log):
    """Evaluates the final (EMA) model on val, logs and prints it (per class too)."""
    m = evaluate_seg_torch(model, val_gts, args.imgsz, nc, names)
    log.write(dict(epoch=args.epochs, **val_columns(m)))
    print(val_text(m), flush=True)
    for kind in ('box', 'mask'):
        for name, v in m[kind]['per_class'].items():
            print(f'  {kind:4s} {name:18s} n={v["npos"]:4d}  AP50 {v["AP50"]:.4f}  '
                  f'AP50-95 {v["AP50_95"]:.4f}', flush=True)
    return m


def export_run(model, args, out, nc, names, check_image):
    """weights.pt, the ONNX (+ .sha256), its cv2.dnn check and timing; returns (path, info)."""
    torch.save({'model': model.state_dict(), 'cfg': args.model, 'nc': nc, 'names': names,
                'imgsz': args.imgsz, 'masks': args.masks, 'kind': 'seg'}, out / 'weights.pt')
    onnx_path = out / f'tubesegnet_{args.model}_{args.imgsz}.onnx'
    ops = export_seg_onnx(model, args.imgsz, onnx_path, names)
    chk = check_seg_onnx_cv2(model, onnx_path, check_image, args.imgsz)
    print(f'onnx: {onnx_path} ops={ops} cv2.dnn outputs {chk["shapes"]} max|diff| boxes '
          f'{chk["max_abs_diff_boxes"]:.2e} scores {chk["max_abs_diff_scores"]:.2e} coefs '
          f'{chk["max_abs_diff_coefs"]:.2e} protos {chk["max_abs_diff_protos"]:.2e}', flush=True)
    if max(chk['max_abs_diff_scores'], chk['max_rel_diff_boxes']) > 1e-4 or \
            max(chk['max_abs_diff_coefs'], chk['max_abs_diff_protos']) > 1e-3:
        print('WARNING: cv2.dnn outputs differ from PyTorch more than expected', flush=True)
    bench = bench_seg_cv2(onnx_path, check_image, args.imgsz, 1, runs=args.bench_runs) \
        if args.bench_runs else None
    if bench:
        print(f'cv2.dnn 1 thread at {args.imgsz}: forward median {bench["forward_median_ms"]:.1f}'
              f' ms, letterbox+blob {bench["preprocess_median_ms"]:.1f} ms ({bench["frame"]} '
              f'frame)', flush=True)
    digest = sha256(onnx_path)
    (out / f'{onnx_path.name}.sha256').write_text(f'{digest}  {onnx_path.name}\n')
    return onnx_path, dict(path=str(onnx_path), bytes=onnx_path.stat().st_size, sha256=digest,
                           opset=12, ops=ops, outputs=['output0', 'output1'], cv2_check=chk,
                           cv2_bench=bench)
