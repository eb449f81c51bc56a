# Table of contents (https://jupyterbook.org/en/stable/structure/toc.html)
format: jb-book
root: book/intro
