belt:
  asset: ../../../../etc/passwd
